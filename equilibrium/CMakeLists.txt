# Equilibrium engine: force tables (HDF5), interpolation, moment-balance solvers.
file(GLOB ELBOW_EQ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(elbow_equilibrium STATIC ${ELBOW_EQ_SOURCES})
target_include_directories(elbow_equilibrium PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(elbow_equilibrium PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(elbow_equilibrium PUBLIC elbow_common Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE ${HDF5_C_LIBRARIES})
