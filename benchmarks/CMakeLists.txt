add_executable(bench_tna bench_tna.cpp)
target_compile_definitions(bench_tna PRIVATE MASONRY_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
target_link_libraries(bench_tna PRIVATE masonry::generator benchmark::benchmark)
masonry_set_warnings(bench_tna)

add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE masonry::sim nlohmann_json::nlohmann_json)
masonry_set_warnings(bench_sim)

add_executable(bench_verify bench_verify.cpp)
target_link_libraries(bench_verify PRIVATE masonry::sim masonry::verify nlohmann_json::nlohmann_json)
masonry_set_warnings(bench_verify)

add_executable(bench_form bench_form.cpp)
target_link_libraries(bench_form PRIVATE masonry::pipeline nlohmann_json::nlohmann_json)
masonry_set_warnings(bench_form)

add_executable(bench_blocks bench_blocks.cpp)
target_link_libraries(bench_blocks PRIVATE masonry::pipeline nlohmann_json::nlohmann_json)
masonry_set_warnings(bench_blocks)

add_executable(bench_table1 bench_table1.cpp)
target_link_libraries(bench_table1 PRIVATE masonry::pipeline nlohmann_json::nlohmann_json)
masonry_set_warnings(bench_table1)

add_executable(bench_speed_error bench_speed_error.cpp)
target_link_libraries(bench_speed_error PRIVATE masonry::pipeline nlohmann_json::nlohmann_json)
masonry_set_warnings(bench_speed_error)

add_executable(bench_lp bench_lp.cpp)
target_link_libraries(bench_lp PRIVATE masonry::sim masonry::verify nlohmann_json::nlohmann_json)
masonry_set_warnings(bench_lp)

add_executable(bench_sim_scenes bench_sim_scenes.cpp)
target_link_libraries(bench_sim_scenes PRIVATE masonry::pipeline nlohmann_json::nlohmann_json)
masonry_set_warnings(bench_sim_scenes)

add_executable(bench_pieces bench_pieces.cpp)
target_link_libraries(bench_pieces PRIVATE masonry::pipeline nlohmann_json::nlohmann_json)
masonry_set_warnings(bench_pieces)
