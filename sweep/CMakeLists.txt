# Sweeps (issue 16): plans of jobs, child processes in slots, MPI ranks when built with OpenMPI.
add_library(masonry_sweep plan.cpp runner.cpp summary.cpp mpi_comm.cpp)
add_library(masonry::sweep ALIAS masonry_sweep)
target_link_libraries(masonry_sweep PUBLIC masonry::pipeline nlohmann_json::nlohmann_json)
if(MPI_C_FOUND)
  target_compile_definitions(masonry_sweep PRIVATE MASONRY_HAVE_MPI)
  target_link_libraries(masonry_sweep PRIVATE MPI::MPI_C)
endif()
masonry_set_warnings(masonry_sweep)
