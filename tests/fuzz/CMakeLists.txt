# The decoders behind every fuzz target, replayed over tests/fuzz/corpus/ by an ordinary unit test;
# with -DCELLPLAN_FUZZ=ON (clang, see run_fuzz.sh) also one libFuzzer binary per decoder.
add_library(cellplan_fuzz_decoders STATIC decoders.cc)
target_include_directories(cellplan_fuzz_decoders PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_fuzz_decoders PUBLIC
  proto cellplan_rpc cellplan_kinematics cellplan_collision cellplan_config
  cellplan_ik_lib cellplan_sequencing cellplan_client cellplan_gateway)

cellplan_add_test(fuzz_regression_test LABEL unit SOURCES fuzz_regression_test.cc
  LIBS cellplan_fuzz_decoders)

option(CELLPLAN_FUZZ "Build libFuzzer targets (clang)" OFF)
if(CELLPLAN_FUZZ)
  foreach(target rpc_envelope ik_request sequence_request path_request plan_request task_file cell_file)
    add_executable(fuzz_${target} fuzz_target.cc)
    target_compile_definitions(fuzz_${target} PRIVATE CELLPLAN_FUZZ_TARGET="${target}")
    target_link_libraries(fuzz_${target} PRIVATE cellplan_fuzz_decoders)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
