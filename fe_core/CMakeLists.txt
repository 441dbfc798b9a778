# FE core: materials, hex27/Q2-Q1 kernels, mesh generation, assembly, sparse solves, Newton.
file(GLOB ELBOW_FE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(elbow_fe STATIC ${ELBOW_FE_SOURCES})
target_include_directories(elbow_fe PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(elbow_fe PRIVATE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(elbow_fe PUBLIC elbow_common Eigen3::Eigen Threads::Threads PRIVATE ${SUITESPARSE_LIBRARIES})
# `#pragma omp simd` in the triangular solves (sparse_solver.cpp): vectorised reductions
# without linking an OpenMP runtime.
target_compile_options(elbow_fe PRIVATE -fopenmp-simd)
