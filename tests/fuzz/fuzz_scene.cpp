// Scene files with `--set` overrides, as `masonry fit|blocks|run|verify|simulate` read them:
// input = scene text, then NUL-separated `--set key=value` strings. A target scene is parsed and
// its grid or file form diagram built and prepared (TNA topology); an assembly scene builds its
// assembly and simulation settings.
#include <string>
#include <vector>

#include "generator/io/scene.h"
#include "sim/assembly_scene.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string all(reinterpret_cast<const char*>(data), size);
  const size_t nul = all.find('\0');
  const std::string text = all.substr(0, nul);
  std::vector<std::string> sets;
  for (size_t at = nul; at != std::string::npos && at < all.size();) {
    const size_t next = all.find('\0', at + 1);
    sets.push_back(all.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1));
    at = next;
  }
  const std::string path = (masonry::fuzz::scratch() / "scene.json").string();
  masonry::fuzz::expect_clean([&] {
    const std::string scene = masonry::gen::apply_overrides(text, sets, path);
    if (masonry::sim::has_assembly(scene)) {
      (void)masonry::sim::parse_assembly_scene(scene, path);
      return;
    }
    (void)masonry::sim::parse_simulation(scene, path);
    const masonry::gen::Scene sc = masonry::gen::parse_scene(scene, path);
    if (!sc.generates_form()) (void)masonry::gen::build_form_diagram(sc);
  });
  return 0;
}
