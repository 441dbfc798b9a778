# What every layer uses: the error types, where the shipped data files are, SHA-256, CSV
# reading and the NLopt wrapper (the one translation unit that sees NLopt).
add_library(elbow_common STATIC data_files.cpp sha256.cpp csv_table.cpp nlopt_minimizer.cpp)
target_include_directories(elbow_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(elbow_common PRIVATE ${CMAKE_DL_LIBS} NLopt::nlopt OpenSSL::Crypto)
# The folder `cmake --install` puts the data into: the last place searched at run time.
target_compile_definitions(elbow_common PRIVATE ELBOW_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/elbow")
