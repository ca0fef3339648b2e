find_package(cmocka REQUIRED)
if(TARGET cmocka::cmocka)
  set(RBL_CMOCKA cmocka::cmocka)
else()
  set(RBL_CMOCKA ${CMOCKA_LIBRARIES})
endif()

set(RBL_TEST_TMP ${CMAKE_CURRENT_BINARY_DIR}/tmp)
file(MAKE_DIRECTORY ${RBL_TEST_TMP})
get_filename_component(RBL_SHARED_DATA ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)

# rbl_test(<name> <source> <libraries...>): one cmocka executable registered with CTest.
function(rbl_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} ${RBL_CMOCKA} rbl_flags)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMOCKA_INCLUDE_DIR})
  target_compile_definitions(${name} PRIVATE RBL_SHARED_DATA="${RBL_SHARED_DATA}"
                             RBL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RBL_TEST_TMP="${RBL_TEST_TMP}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout" SKIP_RETURN_CODE 77)
endfunction()

rbl_test(test_base test_base.c rbl_base)
rbl_test(test_vehicle test_vehicle.c rbl_vehicle)
rbl_test(test_road test_road.c rbl_road)
rbl_test(test_profile test_profile.c rbl_profile)
rbl_test(test_sim test_sim.c rbl_sim)

if(RBL_BUILD_CLI)
  add_test(NAME cli_errors COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors.sh $<TARGET_FILE:ribbonlap_cli>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_errors)
endif()
rbl_test(test_telemetry test_telemetry.c rbl_sim)
rbl_test(test_plots test_plots.c rbl_sim)
if(RBL_BUILD_CLI)
  add_test(NAME plots_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plots_check.sh $<TARGET_FILE:ribbonlap_cli>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/plots_check)
endif()
# (the real-data telemetry run: in the Release build only, 15 s there and 5 min under the sanitizers; the same
# code runs under them in test_telemetry and cli_errors)
if(RBL_BUILD_CLI AND NOT RBL_SANITIZE)
  add_test(NAME telemetry_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/telemetry_check.sh $<TARGET_FILE:ribbonlap_cli>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/telemetry_check)
  set_tests_properties(telemetry_check PROPERTIES SKIP_RETURN_CODE 77)
endif()
# (not in the sanitizer build: an uninstrumented consumer cannot load the ASan-instrumented library)
if(NOT RBL_SANITIZE)
  add_test(NAME install_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh ${PROJECT_BINARY_DIR}
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install_check)
endif()
