# The pytest suites of the elbow package, one CTest entry per file, run by Debian's interpreter
# on the package in build/python. A file that collects no test makes pytest exit 5: a failure.
add_executable(elbow_write_coarse_model write_coarse_model.cpp)
target_compile_definitions(elbow_write_coarse_model PRIVATE ELBOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(elbow_write_coarse_model PRIVATE ${PROJECT_SOURCE_DIR})

file(GLOB ELBOW_PYTEST_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file ${ELBOW_PYTEST_FILES})
  get_filename_component(name ${test_file} NAME_WE)
  add_test(NAME python.${name}
           COMMAND ${CMAKE_COMMAND} -E env
                   PYTHONPATH=${CMAKE_BINARY_DIR}/python PYTHONDONTWRITEBYTECODE=1
                   ELBOW_BIN=$<TARGET_FILE:elbow>
                   ELBOW_WRITE_COARSE_MODEL=$<TARGET_FILE:elbow_write_coarse_model>
                   ELBOW_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                   ELBOW_BUILD_DIR=${CMAKE_BINARY_DIR} ELBOW_CMAKE=${CMAKE_COMMAND}
                   ELBOW_PYTHON_INSTALL_DIR=${ELBOW_PYTHON_INSTALL_DIR}
                   MPLBACKEND=Agg
                   ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
endforeach()
