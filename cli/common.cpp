#include "common.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "masonry/generator/errors.h"
#include "masonry/generator/scene.h"
#include "masonry/sim/recording_io.h"

namespace masonry::cli {

sim::AssemblyScene load_assembly_scene(const std::string& path, const std::vector<std::string>& sets,
                                       const std::string& without_assembly) {
  std::ifstream in(path);
  if (!in) throw IoError(path + ": cannot open scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = gen::apply_overrides(ss.str(), sets, path);
  if (!sim::has_assembly(text)) throw InvalidInput(path + ": " + without_assembly);
  sim::AssemblyScene sc = sim::parse_assembly_scene(text, path);
  for (const auto& w : sc.warnings) std::cerr << path << ": warning: " << w << "\n";
  return sc;
}

void write_frames(gen::AtomicOutputDir& out, const sim::Assembly& a, const sim::Recording& rec) {
  const auto frames = sim::recording_png_frames(a, rec, 6);
  for (size_t k = 0; k < frames.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%02zu.png", k);
    out.write(name, frames[k]);
  }
}

}  // namespace masonry::cli
