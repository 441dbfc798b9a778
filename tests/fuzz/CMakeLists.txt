# The input fuzzer (fuzz_inputs.cpp) under AddressSanitizer and UndefinedBehaviorSanitizer,
# float-cast-overflow included (GCC's -fsanitize=undefined leaves it out). Only the readers
# it drives are compiled with the sanitizers; the rest comes uninstrumented from the Release
# libraries, which keeps this second build to a few sources (about two minutes on 2 cores).
set(ELBOW_SANITIZE_FLAGS -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                         -fno-omit-frame-pointer)
set(sanitized_sources
  ${PROJECT_SOURCE_DIR}/common/csv_table.cpp
  ${PROJECT_SOURCE_DIR}/equilibrium/paper_import.cpp
  ${PROJECT_SOURCE_DIR}/equilibrium/table_file.cpp
  ${PROJECT_SOURCE_DIR}/equilibrium/isolated_call.cpp
  ${PROJECT_SOURCE_DIR}/equilibrium/output_file.cpp
  ${PROJECT_SOURCE_DIR}/service/body_reader.cpp
  ${PROJECT_SOURCE_DIR}/service/query_fields.cpp
  ${PROJECT_SOURCE_DIR}/tabulate/checkpoint.cpp
  ${PROJECT_SOURCE_DIR}/model/model_config.cpp
  ${PROJECT_SOURCE_DIR}/model/validate_model.cpp)
add_executable(fuzz_inputs fuzz_inputs.cpp ${sanitized_sources})
target_compile_options(fuzz_inputs PRIVATE -O1 -g ${ELBOW_SANITIZE_FLAGS})
target_link_options(fuzz_inputs PRIVATE ${ELBOW_SANITIZE_FLAGS})
target_include_directories(fuzz_inputs PRIVATE ${PROJECT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(fuzz_inputs PRIVATE ELBOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(fuzz_inputs PRIVATE elbow_tabulate elbow_model elbow_equilibrium elbow_fe tomlplusplus::tomlplusplus
                                          ${HDF5_C_LIBRARIES} OpenSSL::Crypto)

# 8 s per target, 48 s together (CI budget: at most 60 s of fuzzing).
foreach(target model paper-csv batch-csv solve-body table checkpoint)
  add_test(NAME fuzz_${target} COMMAND fuzz_inputs ${target} 8)
  set_tests_properties(fuzz_${target} PROPERTIES TIMEOUT 120
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1")
endforeach()
