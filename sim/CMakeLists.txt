# Bullet (double precision) lives here and only here. Links generator/core, never the generator's
# solvers: shells arrive as gen::ShellBlocks (plain data).
add_library(masonry_sim world.cpp assemblies.cpp protocols.cpp recording_io.cpp assembly_scene.cpp
                        generated_assembly.cpp shell_physics.cpp sat_cache.cpp)
add_library(masonry::sim ALIAS masonry_sim)
target_link_libraries(masonry_sim PUBLIC masonry::core PRIVATE PkgConfig::BULLET TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json stb)
masonry_set_warnings(masonry_sim)
