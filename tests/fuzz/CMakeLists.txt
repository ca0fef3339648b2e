# Fuzzing (issue 15): one harness per reader, LLVMFuzzerTestOneInput in fuzz_<name>.c.
#  - Every build: fuzz_replay_<name> runs the harness without libFuzzer over regressions/<name> (every input that
#    ever crashed a reader, kept) and corpus/<name> (the seeds), under CTest: in the Release and the ASan+UBSan
#    builds alike.
#  - -DRBL_FUZZ=ON with clang (CC=clang CXX=clang++): fuzz_<name> libFuzzer binaries under ASan+UBSan, and the
#    developers' target `fuzz` (RBL_FUZZ_SECONDS per harness, default 600); .ci/test runs 30 s of each.
set(RBL_FUZZ_HARNESSES csv ribbon edges vehicle npy xyline)
set(RBL_FUZZ_LIBS_csv rbl_base)
set(RBL_FUZZ_LIBS_ribbon rbl_road rbl_profile)
set(RBL_FUZZ_LIBS_edges rbl_road)
set(RBL_FUZZ_LIBS_vehicle rbl_vehicle)
set(RBL_FUZZ_LIBS_npy rbl_vehicle)
set(RBL_FUZZ_LIBS_xyline rbl_road rbl_profile)

foreach(h ${RBL_FUZZ_HARNESSES})
  add_executable(fuzz_replay_${h} fuzz_${h}.c fuzz_replay.c)
  target_link_libraries(fuzz_replay_${h} PRIVATE ${RBL_FUZZ_LIBS_${h}} rbl_flags)
  target_compile_definitions(fuzz_replay_${h} PRIVATE RBL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(fuzz_replay_${h} PROPERTIES LINKER_LANGUAGE CXX)
  add_test(NAME fuzz_regressions_${h} COMMAND fuzz_replay_${h} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h}
           ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h})
  set_tests_properties(fuzz_regressions_${h} PROPERTIES ENVIRONMENT "TMPDIR=${RBL_TEST_TMP}")
endforeach()

if(RBL_FUZZ)
  set(RBL_FUZZ_SECONDS 600 CACHE STRING "Seconds per harness of the 'fuzz' target")
  set(fuzz_bins "")
  foreach(h ${RBL_FUZZ_HARNESSES})
    add_executable(fuzz_${h} fuzz_${h}.c)
    target_link_libraries(fuzz_${h} PRIVATE ${RBL_FUZZ_LIBS_${h}} rbl_flags)
    target_compile_definitions(fuzz_${h} PRIVATE RBL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${h} PROPERTIES LINKER_LANGUAGE CXX)
    list(APPEND fuzz_bins fuzz_${h})
  endforeach()
  add_custom_target(fuzz_harnesses DEPENDS ${fuzz_bins})
  add_custom_target(fuzz
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}
            ${RBL_FUZZ_SECONDS} ${CMAKE_CURRENT_BINARY_DIR}/work
    DEPENDS ${fuzz_bins} USES_TERMINAL
    COMMENT "libFuzzer: ${RBL_FUZZ_SECONDS} s per harness (crashes land in tests/fuzz/regressions/<harness>)")
endif()
