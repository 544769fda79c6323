// Target meshes read with assimp (scene key target.mesh): input = one format byte (OBJ, PLY, STL,
// OFF, glTF) then the file. The mesh becomes the height field and the domain, and a grid form
// diagram is built on it, as `masonry fit` does.
#include "generator/io/scene.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* kExt[] = {"obj", "ply", "stl", "off", "gltf"};
  const std::string ext = kExt[data[0] % 5];
  masonry::fuzz::write_file("mesh." + ext, reinterpret_cast<const char*>(data + 1), size - 1);
  const std::string scene = R"J({"target": {"mesh": "mesh.)J" + ext + R"J("}, "supports": [{"boundary": true}],
    "form_diagram": {"grid": {"nx": 8, "ny": 8}}})J";
  const std::string path = (masonry::fuzz::scratch() / "scene.json").string();
  masonry::fuzz::expect_clean([&] { (void)masonry::gen::build_form_diagram(masonry::gen::parse_scene(scene, path)); });
  return 0;
}
