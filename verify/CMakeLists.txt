# The rigid-block equilibrium LP (CLP). Links generator/core only.
add_library(masonry_verify rbe.cpp rbe_svg.cpp)
add_library(masonry::verify ALIAS masonry_verify)
target_link_libraries(masonry_verify PUBLIC masonry::core PRIVATE PkgConfig::CLP)
masonry_set_warnings(masonry_verify)
