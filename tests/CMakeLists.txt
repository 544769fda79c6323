include(GoogleTest)
set(MASONRY_TEST_DEFS
  MASONRY_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  MASONRY_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

add_executable(generator_tests
  generator/form_diagram_test.cpp
  generator/height_field_test.cpp
  generator/reciprocal_test.cpp
  generator/vertical_test.cpp
  generator/best_fit_test.cpp
  generator/form_generate_test.cpp
  generator/tessellation_test.cpp
  generator/export_test.cpp
  generator/hard_cases_test.cpp
  generator/scene_test.cpp
  generator/loads_test.cpp
  generator/metrics_test.cpp
  generator/equilibrium_fit_test.cpp)
target_include_directories(generator_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(generator_tests PRIVATE ${MASONRY_TEST_DEFS})
target_link_libraries(generator_tests PRIVATE masonry::generator nlohmann_json::nlohmann_json assimp::assimp TinyGLTF::TinyGLTF GTest::gtest_main)
masonry_set_warnings(generator_tests)
gtest_discover_tests(generator_tests DISCOVERY_TIMEOUT 60)

add_executable(sim_tests sim/world_test.cpp sim/protocols_test.cpp sim/shell_physics_test.cpp sim/determinism_test.cpp
  sim/assemblies_test.cpp sim/recording_io_test.cpp)
# masonry::generator only to build shells for the shell-physics tests; sim itself links core only.
# TinyGLTF and stb: recording_io_test reads the GLB and PNG outputs back.
target_link_libraries(sim_tests PRIVATE masonry::sim masonry::generator TinyGLTF::TinyGLTF stb GTest::gtest_main)
masonry_set_warnings(sim_tests)
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60)

add_executable(cli_tests cli/cli_test.cpp cli/bad_input_test.cpp)
target_include_directories(cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(cli_tests PRIVATE ${MASONRY_TEST_DEFS} MASONRY_BINARY="$<TARGET_FILE:masonry>")
target_link_libraries(cli_tests PRIVATE masonry::pipeline nlohmann_json::nlohmann_json stb GTest::gtest_main)
add_dependencies(cli_tests masonry)
masonry_set_warnings(cli_tests)
gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60)

# Exported GLB opened by its consumer's reference validator (node + tests/web/node_modules,
# installed by scripts/setup.sh).
add_test(NAME gltf_validator.collapse_glb
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/web/check_glb.sh $<TARGET_FILE:masonry> ${PROJECT_SOURCE_DIR})

add_executable(verify_tests verify/rbe_test.cpp)
target_link_libraries(verify_tests PRIVATE masonry::verify masonry::sim GTest::gtest_main)
masonry_set_warnings(verify_tests)
gtest_discover_tests(verify_tests DISCOVERY_TIMEOUT 60)
add_test(NAME gltf_validator.blocks_glb
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/web/check_blocks_glb.sh $<TARGET_FILE:masonry> ${PROJECT_SOURCE_DIR})
