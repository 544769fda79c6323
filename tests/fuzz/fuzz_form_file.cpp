// Form-diagram files (the neutral JSON of RhinoVAULT peers, scene key form_diagram.file): input =
// the file. Read, checked and prepared as `masonry fit` does (supports, TNA topology).
#include "generator/io/scene.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  masonry::fuzz::write_file("form.json", reinterpret_cast<const char*>(data), size);
  static const std::string scene = R"J({"target": {"function": "1 - 0.2*(x^2 + y^2)"},
    "supports": [{"boundary": true}], "form_diagram": {"file": "form.json"}})J";
  const std::string path = (masonry::fuzz::scratch() / "scene.json").string();
  masonry::fuzz::expect_clean([&] { (void)masonry::gen::build_form_diagram(masonry::gen::parse_scene(scene, path)); });
  return 0;
}
