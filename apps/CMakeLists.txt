# The `elbow` command-line program: one thin file per group of subcommands.
file(GLOB ELBOW_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(elbow ${ELBOW_APP_SOURCES})
target_link_libraries(elbow PRIVATE elbow_fe elbow_equilibrium elbow_model CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(elbow PRIVATE ELBOW_PAPER_TABLES="${PROJECT_SOURCE_DIR}/tests/data/paper_force_tables.csv")
# The shipped default force table (`elbow tabulate --out data/elbow_table.h5`), used when no --table is given.
target_compile_definitions(elbow PRIVATE ELBOW_DEFAULT_TABLE="${PROJECT_SOURCE_DIR}/data/elbow_table.h5"
                                         ELBOW_TABLE5_SERIES="${PROJECT_SOURCE_DIR}/data/table5_series.csv")
