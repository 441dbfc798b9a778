# The tabulation job: the model over the (θ, α) grid in segments (column solver), threads,
# checkpoints, MPI ranks, progress.
file(GLOB ELBOW_TABULATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(elbow_tabulate STATIC ${ELBOW_TABULATE_SOURCES})
target_link_libraries(elbow_tabulate PUBLIC elbow_model PRIVATE MPI::MPI_C)
# mpi.h would otherwise pull in OpenMPI's deprecated C++ bindings, which need libmpi_cxx.
set_source_files_properties(mpi_ranks.cpp PROPERTIES COMPILE_DEFINITIONS "OMPI_SKIP_MPICXX;MPICH_SKIP_MPICXX")
