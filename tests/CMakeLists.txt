# One GoogleTest executable per pipeline stage; CLI tests run the real `elbow` binary.
include(GoogleTest)
foreach(stage fe_core equilibrium tabulate cli)
  file(GLOB stage_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp)
  if(stage_sources)
    add_executable(${stage}_tests ${stage_sources})
    target_link_libraries(${stage}_tests PRIVATE elbow_fe elbow_equilibrium elbow_model GTest::gtest_main nlohmann_json::nlohmann_json)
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
    target_compile_definitions(${name} PRIVATE ELBOW_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  endforeach()
endif()

add_subdirectory(fuzz)
