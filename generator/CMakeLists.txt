add_library(masonry_generator
  src/domain.cpp
  src/height_field.cpp
  src/form_diagram.cpp
  src/reciprocal.cpp
  src/loads.cpp
  src/vertical.cpp
  src/best_fit.cpp
  src/metrics.cpp
  src/hausdorff_cgal.cpp
  src/scene.cpp
  src/output.cpp
  src/blocks.cpp
  src/domain_mesh_cgal.cpp
  src/curvature_cgal.cpp
  src/flow.cpp
  src/cross_field.cpp
  src/remesh.cpp
  src/remesh_cgal.cpp
  src/form_generate.cpp
  src/form_svg.cpp
  src/tessellation.cpp
  src/blocks_cgal.cpp
  src/export.cpp
)
add_library(masonry::generator ALIAS masonry_generator)
target_include_directories(masonry_generator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE src)
target_link_libraries(masonry_generator
  PUBLIC Eigen3::Eigen
  PRIVATE SuiteSparse::CHOLMOD CGAL::CGAL assimp::assimp nlohmann_json::nlohmann_json muparser::muparser stb
          TinyGLTF::TinyGLTF minizip)
masonry_set_warnings(masonry_generator)
# CGAL headers trip GCC 12's -Wmaybe-uninitialized at -O2 with sanitizers (Epic_converter.h:141,
# a default-constructed Line_2 returned in a pair); not our code.
set_source_files_properties(src/domain_mesh_cgal.cpp src/curvature_cgal.cpp src/remesh_cgal.cpp src/blocks_cgal.cpp
                            src/hausdorff_cgal.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
if(MASONRY_ENABLE_SANITIZERS)
  # CGAL's Arrangement_2 iterators downcast DCEL list nodes (Arrangement_2_iterators.h:293), which
  # UBSan's vptr check reports inside CGAL; the rest of UBSan stays on for that file.
  set_property(SOURCE src/remesh_cgal.cpp APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
