# The generator, one library per stage folder (DESIGN.md). Dependencies point one way:
#   core  <- tna (§3, §5)  <- form (§4)  <- blocks (§6)  <- io (scene model, writers)
# core links Eigen only: sim/ and verify/ link it without CGAL, CHOLMOD or assimp.
# CGAL-heavy code sits in the few *_cgal.cpp translation units (each ~50 s to compile).
set(MASONRY_CGAL_SOURCES form/domain_mesh_cgal.cpp form/curvature_cgal.cpp form/remesh_cgal.cpp
                         blocks/solid_check_cgal.cpp tna/hausdorff_cgal.cpp tna/polygon_cdt_cgal.cpp)
# CGAL headers trip GCC 12's -Wmaybe-uninitialized at -O2 with sanitizers (Epic_converter.h:141,
# a default-constructed Line_2 returned in a pair); not our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(${MASONRY_CGAL_SOURCES} PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
endif()
if(MASONRY_ENABLE_SANITIZERS)
  # CGAL's Arrangement_2 iterators downcast DCEL list nodes (Arrangement_2_iterators.h:293), which
  # UBSan's vptr check reports inside CGAL; the rest of UBSan stays on for that file.
  set_property(SOURCE form/remesh_cgal.cpp APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=vptr)
endif()

add_library(masonry_core core/block.cpp core/domain.cpp core/height_field.cpp core/input_file.cpp core/json_reader.cpp core/pattern_edges.cpp core/raster.cpp)
add_library(masonry::core ALIAS masonry_core)
target_include_directories(masonry_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(masonry_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE stb)

add_library(masonry_tna tna/form_diagram.cpp tna/form_diagram_json.cpp tna/reciprocal.cpp tna/loads.cpp
                        tna/vertical.cpp tna/best_fit.cpp tna/equilibrium_fit.cpp tna/metrics.cpp tna/hausdorff_cgal.cpp
                        tna/polygon_cdt_cgal.cpp)
add_library(masonry::tna ALIAS masonry_tna)
target_link_libraries(masonry_tna PUBLIC masonry::core PRIVATE SuiteSparse::CHOLMOD CGAL::CGAL)

add_library(masonry_form form/domain_mesh_cgal.cpp form/curvature_cgal.cpp form/flow.cpp form/cross_field.cpp
                         form/streamlines.cpp form/remesh.cpp form/remesh_cgal.cpp form/form_generate.cpp)
add_library(masonry::form ALIAS masonry_form)
target_link_libraries(masonry_form PUBLIC masonry::core masonry::tna PRIVATE SuiteSparse::CHOLMOD CGAL::CGAL)

add_library(masonry_blocks blocks/tessellation.cpp blocks/quad_mesh.cpp blocks/course_field.cpp blocks/stagger.cpp
                           blocks/polygons.cpp blocks/block_info.cpp blocks/block_forces.cpp blocks/joint_axes.cpp blocks/solids.cpp blocks/solid_check_cgal.cpp)
add_library(masonry::blocks ALIAS masonry_blocks)
target_link_libraries(masonry_blocks PUBLIC masonry::core masonry::form PRIVATE CGAL::CGAL SuiteSparse::CHOLMOD)

add_library(masonry_io io/scene.cpp io/targets.cpp io/output.cpp io/export.cpp io/print_kit.cpp io/form_svg.cpp)
add_library(masonry::io ALIAS masonry_io)
target_link_libraries(masonry_io PUBLIC masonry::core masonry::tna masonry::form masonry::blocks
  PRIVATE assimp::assimp nlohmann_json::nlohmann_json muparser::muparser stb TinyGLTF::TinyGLTF minizip)

# Everything of the generator (tests, benchmarks).
add_library(masonry_generator INTERFACE)
add_library(masonry::generator ALIAS masonry_generator)
target_link_libraries(masonry_generator INTERFACE masonry::core masonry::tna masonry::form masonry::blocks masonry::io)

foreach(t masonry_core masonry_tna masonry_form masonry_blocks masonry_io)
  masonry_set_warnings(${t})
endforeach()
