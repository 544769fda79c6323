# The command line: parses arguments, calls pipeline/, writes files. One file per subcommand.
add_executable(masonry main.cpp guarded.cpp cmd_form.cpp cmd_fit.cpp cmd_blocks.cpp cmd_simulate.cpp cmd_verify.cpp cmd_run.cpp cmd_sweep.cpp cmd_view.cpp)
target_compile_definitions(masonry PRIVATE MASONRY_VERSION="${PROJECT_VERSION}")
target_link_libraries(masonry PRIVATE masonry::pipeline masonry::sweep CLI11::CLI11 PkgConfig::HTTPLIB)
masonry_set_warnings(masonry)
set_target_properties(masonry PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The browser viewer (web/, issue 17): web/src/viewer.js and three.js from web/node_modules (npm ci,
# scripts/setup.sh) bundled by esbuild into one script that `masonry view` serves or inlines.
set(MASONRY_VIEWER_JS ${PROJECT_BINARY_DIR}/web/viewer.js)
set(ESBUILD ${PROJECT_SOURCE_DIR}/web/node_modules/.bin/esbuild)
if(EXISTS ${ESBUILD})
  add_custom_command(OUTPUT ${MASONRY_VIEWER_JS}
                     COMMAND ${ESBUILD} ${PROJECT_SOURCE_DIR}/web/src/viewer.js --bundle --format=iife --minify --log-level=warning
                             --outfile=${MASONRY_VIEWER_JS}
                     DEPENDS ${PROJECT_SOURCE_DIR}/web/src/viewer.js ${PROJECT_SOURCE_DIR}/web/package-lock.json
                     COMMENT "esbuild: web/src/viewer.js + three.js -> web/viewer.js")
  add_custom_target(viewer_bundle ALL DEPENDS ${MASONRY_VIEWER_JS})
  add_dependencies(masonry viewer_bundle)
else()
  message(STATUS "web/node_modules/.bin/esbuild not found (npm ci in web/): `masonry view` will say the viewer is not built")
endif()
target_compile_definitions(masonry PRIVATE MASONRY_VIEWER_JS="${MASONRY_VIEWER_JS}" MASONRY_VIEWER_HTML="${PROJECT_SOURCE_DIR}/web/index.html")
