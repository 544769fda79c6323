# The static verdicts: the rigid-block equilibrium LP (interior point on CHOLMOD; CLP) and the quasi-static contact model
# (CHOLMOD), and the blocks that can drop out of their joints (kinematics.h). Links generator/core only.
add_library(masonry_verify rbe.cpp rbe_ipm.cpp rbe_svg.cpp contact.cpp kinematics.cpp)
add_library(masonry::verify ALIAS masonry_verify)
target_link_libraries(masonry_verify PUBLIC masonry::core PRIVATE PkgConfig::CLP SuiteSparse::CHOLMOD)
masonry_set_warnings(masonry_verify)
