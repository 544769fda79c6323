// Sweep files, as `masonry sweep` reads them before any job runs: the input is the sweep's text;
// it sits in a scratch folder next to a copy of the arch and a target scene (`"scenes":
// ["arch.json"]` or `["vault.json"]` resolve), and is parsed, expanded and its key paths checked.
#include <string>

#include "sweep/sweep.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool scenes = [] {
    const std::string arch = R"J({"name": "arch", "assembly": {"arch": {"blocks": 20, "radius": 1.0, "thickness": 0.15, "depth": 0.5}},
      "material": {"density": 2000}, "simulation": {"preset": "screening", "friction": 0.8}})J";
    const std::string vault = R"J({"name": "vault", "target": {"function": "1 - 0.25*(x^2 + y^2)"},
      "domain": {"outer": [[-1,-1],[1,-1],[1,1],[-1,1]]}, "supports": [{"boundary": "outer"}],
      "material": {"density": 2000, "thickness": 0.05}, "form_diagram": {"grid": {"nx": 6, "ny": 6}}})J";
    masonry::fuzz::write_file("arch.json", arch.data(), arch.size());
    masonry::fuzz::write_file("vault.json", vault.data(), vault.size());
    return true;
  }();
  (void)scenes;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string path = (masonry::fuzz::scratch() / "sweep.json").string();
  masonry::fuzz::expect_clean([&] {
    const masonry::sweep::Sweep s = masonry::sweep::parse_sweep(text, path);
    masonry::sweep::validate_keys(s);
  });
  return 0;
}
