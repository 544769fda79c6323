# The command line: parses arguments, calls pipeline/, writes files. One file per subcommand.
add_executable(masonry main.cpp guarded.cpp cmd_form.cpp cmd_fit.cpp cmd_blocks.cpp cmd_simulate.cpp cmd_verify.cpp cmd_run.cpp)
target_compile_definitions(masonry PRIVATE MASONRY_VERSION="${PROJECT_VERSION}")
target_link_libraries(masonry PRIVATE masonry::pipeline CLI11::CLI11)
masonry_set_warnings(masonry)
set_target_properties(masonry PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
