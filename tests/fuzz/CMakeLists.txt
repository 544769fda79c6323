# libFuzzer targets (clang only: scripts/configure.sh build-asan configures the clang build with ASan + UBSan and
# -fsanitize=fuzzer-no-link on every library, so coverage guides the fuzzer through our readers).
# Seed corpora: tests/fuzz/corpus/<target>/ (scenes/ and tests/data/ files, and every crash found).
set(MASONRY_FUZZ_TARGETS fuzz_scene fuzz_form_file fuzz_mesh fuzz_heightmap fuzz_assembly fuzz_sweep)
add_custom_target(fuzzers)
foreach(t ${MASONRY_FUZZ_TARGETS})
  add_executable(${t} ${t}.cpp)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${t} PRIVATE masonry::generator masonry::sim)
  if(t STREQUAL "fuzz_sweep")
    target_link_libraries(${t} PRIVATE masonry::sweep)
  endif()
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers ${t})
endforeach()
