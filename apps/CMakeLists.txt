# The front end shared by the `elbow` command line, the lookup service and the Python module:
# where the table and model come from (force_setup), what a query runs on (solve_backend), and
# one FE state of a muscle (muscle_force).
set(ELBOW_FRONTEND_SOURCES force_setup.cpp solve_backend.cpp muscle_force.cpp)
add_library(elbow_frontend STATIC ${ELBOW_FRONTEND_SOURCES})
target_link_libraries(elbow_frontend PUBLIC elbow_fe elbow_equilibrium elbow_model elbow_tabulate nlohmann_json::nlohmann_json)

# The `elbow` command-line program: one thin file per group of subcommands.
file(GLOB ELBOW_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(TRANSFORM ELBOW_FRONTEND_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
list(REMOVE_ITEM ELBOW_APP_SOURCES ${ELBOW_FRONTEND_SOURCES})
add_executable(elbow ${ELBOW_APP_SOURCES})
target_link_libraries(elbow PRIVATE elbow_frontend elbow_service CLI11::CLI11)
install(TARGETS elbow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
