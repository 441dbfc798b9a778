# One GoogleTest executable per pipeline stage; CLI tests run the real `elbow` binary.
include(GoogleTest)
foreach(stage fe_core equilibrium tabulate cli)
  file(GLOB stage_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp)
  if(stage_sources)
    add_executable(${stage}_tests ${stage_sources})
    target_link_libraries(${stage}_tests PRIVATE elbow_fe elbow_equilibrium elbow_model elbow_tabulate GTest::gtest_main nlohmann_json::nlohmann_json)
    target_compile_definitions(${stage}_tests PRIVATE
      ELBOW_BIN="$<TARGET_FILE:elbow>"
      ELBOW_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
      ELBOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    if(stage STREQUAL "cli")
      add_dependencies(${stage}_tests elbow)
    endif()
    gtest_discover_tests(${stage}_tests DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

if(ELBOW_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  foreach(src ${bench_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE elbow_fe elbow_equilibrium benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE ELBOW_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                               ELBOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
  target_link_libraries(bench_service PRIVATE elbow_service)
  target_link_libraries(bench_live PRIVATE elbow_model)
endif()

# scripts/figures.py and the export files (.sto, .pvd/.vtu): pytest on Debian's python3 with
# python3-matplotlib, -h5py, -numpy, -pytest (scripts/setup.sh), on tables the tests make.
add_test(NAME figures_and_exports
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/figures)
set_tests_properties(figures_and_exports PROPERTIES
                     ENVIRONMENT "ELBOW_BIN=$<TARGET_FILE:elbow>;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg"
                     TIMEOUT 600)
# The lookup service: the tests start the real `elbow serve` on a free loopback port and talk to
# it through the service's own HTTP client (service/http.hpp).
file(GLOB service_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/service/*.cpp)
add_executable(service_tests ${service_sources})
target_link_libraries(service_tests PRIVATE elbow_service GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(service_tests PRIVATE
  ELBOW_BIN="$<TARGET_FILE:elbow>"
  ELBOW_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  ELBOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(service_tests elbow)
gtest_discover_tests(service_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 240)

# The page in a real browser: Debian's chromium driven by playwright-core (tests/browser/,
# installed by scripts/setup.sh). Without node the test still exists, and fails.
find_program(NODE_EXECUTABLE node)
add_test(NAME service_page_browser
         COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/page_test.mjs $<TARGET_FILE:elbow>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/paper_force_tables.csv ${CMAKE_BINARY_DIR}/service_page.png)
set_tests_properties(service_page_browser PROPERTIES TIMEOUT 120)
# `cmake --install` of the program and its data into a temporary prefix, moved before it runs.
add_test(NAME install_and_move COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh ${CMAKE_BINARY_DIR})
set_tests_properties(install_and_move PROPERTIES TIMEOUT 120)
add_subdirectory(fuzz)
