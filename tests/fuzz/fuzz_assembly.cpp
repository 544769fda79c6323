// Validation-assembly scenes (`assembly` key: arch, barrel, incline, stack; `simulation`
// settings), as `masonry simulate|verify` read them: input = the scene text. The assembly's
// blocks are built (geometry, masses, interfaces' inputs).
#include "sim/assembly_scene.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string path = (masonry::fuzz::scratch() / "assembly.json").string();
  masonry::fuzz::expect_clean([&] {
    if (masonry::sim::has_assembly(text)) (void)masonry::sim::parse_assembly_scene(text, path);
  });
  return 0;
}
