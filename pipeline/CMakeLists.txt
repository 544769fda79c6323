# The stages wired together (DESIGN.md "pipeline"): used by the CLI and by every benchmark.
add_library(masonry_pipeline pipeline.cpp report.cpp outputs.cpp)
add_library(masonry::pipeline ALIAS masonry_pipeline)
find_package(Threads REQUIRED)  # run_target: the static verdicts beside Bullet
target_link_libraries(masonry_pipeline PUBLIC masonry::generator masonry::sim masonry::verify nlohmann_json::nlohmann_json
                      PRIVATE Threads::Threads)
masonry_set_warnings(masonry_pipeline)
