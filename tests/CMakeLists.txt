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
  generator/equilibrium_fit_test.cpp
  generator/block_forces_test.cpp
  generator/pattern_edges_test.cpp)
target_include_directories(generator_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(generator_tests PRIVATE ${MASONRY_TEST_DEFS})
target_link_libraries(generator_tests PRIVATE masonry::generator nlohmann_json::nlohmann_json assimp::assimp TinyGLTF::TinyGLTF GTest::gtest_main)
masonry_set_warnings(generator_tests)
gtest_discover_tests(generator_tests DISCOVERY_TIMEOUT 60)

add_executable(sim_tests sim/world_test.cpp sim/protocols_test.cpp sim/shell_physics_test.cpp sim/determinism_test.cpp
  sim/assemblies_test.cpp sim/recording_io_test.cpp sim/sat_cache_test.cpp)
# masonry::generator only to build shells for the shell-physics tests; sim itself links core only.
# TinyGLTF and stb: recording_io_test reads the GLB and PNG outputs back. Bullet: sat_cache_test
# checks sim/sat_cache.h's rotation bound, a function of Bullet transforms (sim's own internals).
target_link_libraries(sim_tests PRIVATE masonry::sim masonry::generator TinyGLTF::TinyGLTF stb PkgConfig::BULLET GTest::gtest_main)
masonry_set_warnings(sim_tests)
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60)

add_executable(cli_tests cli/cli_test.cpp cli/bad_input_test.cpp cli/robustness_test.cpp)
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

add_executable(verify_tests verify/rbe_test.cpp verify/contact_test.cpp verify/bullet_lp_test.cpp verify/kinematics_test.cpp)
target_link_libraries(verify_tests PRIVATE masonry::verify masonry::sim GTest::gtest_main)
masonry_set_warnings(verify_tests)
gtest_discover_tests(verify_tests DISCOVERY_TIMEOUT 60)
add_test(NAME gltf_validator.blocks_glb
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/web/check_blocks_glb.sh $<TARGET_FILE:masonry> ${PROJECT_SOURCE_DIR})

# The files of one small `masonry run` opened by the programs users open them with (issue 14):
# the Khronos validator, three.js GLTFLoader in headless Chromium, PrusaSlicer's CLI, and a
# standard-library reader that checks one block numbering across all files. A client that is
# not installed makes its test SKIP (return code 77), never pass.
set(EXPORTS_RUN ${CMAKE_CURRENT_BINARY_DIR}/exports-run)
add_test(NAME exports.run
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/web/run_exports.sh $<TARGET_FILE:masonry> ${PROJECT_SOURCE_DIR} ${EXPORTS_RUN})
set_tests_properties(exports.run PROPERTIES FIXTURES_SETUP exports_run TIMEOUT 900)
add_test(NAME exports.one_numbering COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/web/check_ids.py ${EXPORTS_RUN})
add_test(NAME exports.khronos_validator
         COMMAND bash -c "node ${CMAKE_CURRENT_SOURCE_DIR}/web/validate_gltf.js ${EXPORTS_RUN}/blocks.glb && node ${CMAKE_CURRENT_SOURCE_DIR}/web/validate_gltf.js ${EXPORTS_RUN}/collapse.glb")
add_test(NAME exports.threejs_blocks
         COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/web/threejs_check.js ${EXPORTS_RUN}/blocks.glb --parts ${EXPORTS_RUN}/parts.json --expect-up-y)
add_test(NAME exports.threejs_collapse
         COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/web/threejs_check.js ${EXPORTS_RUN}/collapse.glb --parts ${EXPORTS_RUN}/parts.json --expect-up-y)
add_test(NAME exports.prusaslicer_plates
         COMMAND bash -c "bash ${CMAKE_CURRENT_SOURCE_DIR}/web/slice_check.sh ${EXPORTS_RUN}/gcode ${EXPORTS_RUN}/plates/*.3mf && bash ${CMAKE_CURRENT_SOURCE_DIR}/web/slice_check.sh --first-layer ${EXPORTS_RUN}/plates/*.3mf")
add_test(NAME exports.teaser_kit_slices
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/web/teaser_kit.sh $<TARGET_FILE:masonry> ${PROJECT_SOURCE_DIR})
# slicing takes ~2 min and tests the slicer's view of the files: Release pass only (scripts/test.sh)
set_tests_properties(exports.teaser_kit_slices PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS slow_client)
set_tests_properties(exports.one_numbering exports.khronos_validator exports.threejs_blocks exports.threejs_collapse
                     exports.prusaslicer_plates PROPERTIES FIXTURES_REQUIRED exports_run SKIP_RETURN_CODE 77 TIMEOUT 600)

# The generality suite (issue 19): scenes generated from a fixed seed by scenes/generality/generate.py,
# a fast subset run through `masonry blocks` (benchmarks/generality/run.py; the whole suite is a
# benchmark, see benchmarks/results/2core-x86_64/generality.md). Each must pass: self-supporting,
# Err <= 1e-10, valid blocks; or not_reachable_in_compression where the scene is impossible.
# The suite is generated once (a fixture); each scene of the subset is its own test, so that ctest
# spreads them over the cores (one test of all eight took 12 of the sanitizer pass's 27 min alone).
set(GENERALITY_SUITE ${CMAKE_CURRENT_BINARY_DIR}/generality_suite)
add_test(NAME generality_suite.generate
         COMMAND bash -c "rm -rf ${GENERALITY_SUITE} && python3 ${PROJECT_SOURCE_DIR}/scenes/generality/generate.py --seed 19 --out ${GENERALITY_SUITE} >/dev/null")
set_tests_properties(generality_suite.generate PROPERTIES FIXTURES_SETUP generality_suite TIMEOUT 300)
foreach(scene a_freeform_crease_rect_hole b_L_all_but_one_edge c_disk_two_round_holes d_barrel_4x5_open_ends
              e_triangle_corner_points x_cantilever_droop x_inverted_bowl rect_0p1m_paraboloid)
  add_test(NAME generality_suite.${scene}
           COMMAND bash -c "set -e; d=$(mktemp -d); trap 'rm -rf $d' EXIT; python3 ${PROJECT_SOURCE_DIR}/benchmarks/generality/run.py --masonry $<TARGET_FILE:masonry> --suite ${GENERALITY_SUITE} --out $d/run --require-pass --only ${scene}")
  set_tests_properties(generality_suite.${scene} PROPERTIES FIXTURES_REQUIRED generality_suite TIMEOUT 1200)
endforeach()

# `masonry sweep` (issue 16): the plan (unit tests) and whole sweeps through the binary, locally and,
# when built with OpenMPI, under mpirun -np 2 (tests/sweep/sweep_test.py).
add_executable(sweep_tests sweep/plan_test.cpp)
target_compile_definitions(sweep_tests PRIVATE ${MASONRY_TEST_DEFS})
target_link_libraries(sweep_tests PRIVATE masonry::sweep GTest::gtest_main)
masonry_set_warnings(sweep_tests)
gtest_discover_tests(sweep_tests DISCOVERY_TIMEOUT 60)
set(SWEEP_CASES failures resume bad_input)
if(MPI_C_FOUND)
  set(SWEEP_MPIRUN ${MPIEXEC_EXECUTABLE})
  list(APPEND SWEEP_CASES same)
else()
  set(SWEEP_MPIRUN "")
  list(APPEND SWEEP_CASES same no_mpi)
endif()
foreach(case ${SWEEP_CASES})
  add_test(NAME sweep.${case}
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/sweep/sweep_test.py $<TARGET_FILE:masonry> ${CMAKE_CURRENT_SOURCE_DIR}/data/sweep
                   ${CMAKE_CURRENT_BINARY_DIR}/sweep-work ${case} ${SWEEP_MPIRUN})
  set_tests_properties(sweep.${case} PROPERTIES TIMEOUT 900)
endforeach()

# The browser viewer (issue 17): `masonry view` served and `--export`ed, opened in headless Chromium
# (tests/web/viewer_check.js, playwright-core): a recorded arch collapse and the generated vault of
# exports.run; bad input and a malformed GLB (tests/web/view_cli.sh). SKIP (77) without chromium.
set(VIEWER_ARCH ${CMAKE_CURRENT_BINARY_DIR}/viewer-arch)
add_test(NAME viewer.arch_run
         COMMAND bash -c "rm -rf '${VIEWER_ARCH}' && '$<TARGET_FILE:masonry>' simulate '${PROJECT_SOURCE_DIR}/scenes/arch.json' --protocol point-load --record --out '${VIEWER_ARCH}' -q")
set_tests_properties(viewer.arch_run PROPERTIES FIXTURES_SETUP viewer_arch TIMEOUT 300)
add_test(NAME viewer.arch COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer_check.js $<TARGET_FILE:masonry> ${VIEWER_ARCH} --expect-blocks 20)
add_test(NAME viewer.arch_export COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer_check.js $<TARGET_FILE:masonry> ${VIEWER_ARCH} --export --expect-blocks 20)
set_tests_properties(viewer.arch viewer.arch_export PROPERTIES FIXTURES_REQUIRED viewer_arch SKIP_RETURN_CODE 77 TIMEOUT 600)
add_test(NAME viewer.generated COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer_check.js $<TARGET_FILE:masonry> ${EXPORTS_RUN} --parts ${EXPORTS_RUN}/parts.json)
add_test(NAME viewer.generated_export
         COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer_check.js $<TARGET_FILE:masonry> ${EXPORTS_RUN} --export --parts ${EXPORTS_RUN}/parts.json)
set_tests_properties(viewer.generated viewer.generated_export PROPERTIES FIXTURES_REQUIRED exports_run SKIP_RETURN_CODE 77 TIMEOUT 600)
add_test(NAME viewer.bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/web/view_cli.sh $<TARGET_FILE:masonry> ${CMAKE_CURRENT_BINARY_DIR}/viewer-cli)
set_tests_properties(viewer.bad_input PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
