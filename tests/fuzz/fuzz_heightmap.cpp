// Heightmap images (scene key target.heightmap; PNG, JPEG, BMP, PGM... through stb_image): input
// = the image file. Decoded, made the height field, a grid form diagram built on it.
#include "generator/io/scene.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  masonry::fuzz::write_file("height.png", reinterpret_cast<const char*>(data), size);
  static const std::string scene = R"J({"target": {"heightmap": "height.png", "size": [4, 3], "height": 1.5},
    "supports": [{"boundary": true}], "form_diagram": {"grid": {"nx": 8, "ny": 6}}})J";
  const std::string path = (masonry::fuzz::scratch() / "scene.json").string();
  masonry::fuzz::expect_clean([&] { (void)masonry::gen::build_form_diagram(masonry::gen::parse_scene(scene, path)); });
  return 0;
}
