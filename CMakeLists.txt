cmake_minimum_required(VERSION 3.22)
project(elbow VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra)

# The element kernels are fixed-size Eigen products: built for the machine's own vector
# units (AVX2/AVX-512 with FMA instead of SSE2) a tangent assembly takes 30 % less time
# (bench_fe BM_Assembly, docs/tabulate.md). Turn it off for a binary that must run elsewhere.
option(ELBOW_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
if(ELBOW_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native ELBOW_HAVE_MARCH_NATIVE)
  if(ELBOW_HAVE_MARCH_NATIVE)
    add_compile_options(-march=native)
    # GCC 12 warns about its own avx512fintrin.h on Eigen's packet code (GCC bug 105593,
    # fixed in 13): hundreds of false -Wmaybe-uninitialized lines would drown real warnings.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      add_compile_options(-Wno-maybe-uninitialized)
    endif()
  endif()
endif()

option(ELBOW_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ELBOW_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(ELBOW_BUILD_PYTHON "Build the Python module elbow (pybind11) into build/python/elbow" ON)
# The Python extension is a shared object that links the static libraries: their code must be
# position-independent.
if(ELBOW_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(MPI REQUIRED COMPONENTS C)  # OpenMPI; initialised only under mpirun (tabulate/mpi_ranks.cpp)

# SuiteSparse 5.x on Debian ships no CMake config: locate UMFPACK and its companions directly.
find_path(SUITESPARSE_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib umfpack cholmod amd colamd suitesparseconfig)
  find_library(SUITESPARSE_${lib}_LIBRARY ${lib} REQUIRED)
  list(APPEND SUITESPARSE_LIBRARIES ${SUITESPARSE_${lib}_LIBRARY})
endforeach()

include(GNUInstallDirs)
# The shipped data files (common/data_files.hpp): linked into build/share/elbow, so that the
# build tree finds them the way an installed copy finds PREFIX/share/elbow.
set(ELBOW_DATA_FILES data/upper_limb.toml data/elbow_table.h5 data/table5_series.csv tests/data/paper_force_tables.csv)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/elbow)
foreach(f ${ELBOW_DATA_FILES})
  get_filename_component(name ${f} NAME)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${f} ${CMAKE_BINARY_DIR}/share/elbow/${name} SYMBOLIC)
endforeach()
install(FILES ${ELBOW_DATA_FILES} DESTINATION ${CMAKE_INSTALL_DATADIR}/elbow COMPONENT runtime)

add_subdirectory(common)
add_subdirectory(fe_core)
add_subdirectory(equilibrium)
add_subdirectory(model)
add_subdirectory(tabulate)
add_subdirectory(apps)
add_subdirectory(service)

if(ELBOW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# After enable_testing(): python/tests registers the pytest suites with CTest.
if(ELBOW_BUILD_PYTHON)
  add_subdirectory(python)
endif()
