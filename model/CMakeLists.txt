# The upper-limb model: configuration, muscle meshes, θ/α-driven solves, lines of action and
# lever arms, calibration against the paper, the live FE force source. Where fe_core/ and
# equilibrium/ meet.
file(GLOB ELBOW_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(elbow_model STATIC ${ELBOW_MODEL_SOURCES})
target_link_libraries(elbow_model PUBLIC elbow_common elbow_fe elbow_equilibrium Threads::Threads PRIVATE tomlplusplus::tomlplusplus)
