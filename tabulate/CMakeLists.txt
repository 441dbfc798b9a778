# The upper-limb model (configuration, muscle meshes, θ/α-driven solves); the tabulator
# that runs it over the grid (threads, checkpoints, MPI ranks).
file(GLOB ELBOW_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(elbow_model STATIC ${ELBOW_MODEL_SOURCES})
target_include_directories(elbow_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(elbow_model PUBLIC elbow_common elbow_fe elbow_equilibrium Threads::Threads PRIVATE tomlplusplus::tomlplusplus MPI::MPI_C)
# mpi.h would otherwise pull in OpenMPI's deprecated C++ bindings, which need libmpi_cxx.
set_source_files_properties(mpi_ranks.cpp PROPERTIES COMPILE_DEFINITIONS "OMPI_SKIP_MPICXX;MPICH_SKIP_MPICXX")
