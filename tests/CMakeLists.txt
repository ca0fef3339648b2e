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
  rbl_test(test_serve test_serve.c rbl_serve)
  # `ribbonlap serve` over HTTP (hostile requests) and in Debian's headless Chromium, with Debian's Python
  # (python3-selenium, python3-pil); both use the Mugello ribbons that serve_ribbons builds once
  find_program(RBL_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT RBL_PYTHON3)
    set(RBL_PYTHON3 /usr/bin/python3)
  endif()
  set(RBL_SERVE_WORK ${CMAKE_CURRENT_BINARY_DIR}/serve)
  set(RBL_SERVE_ROAD_STEP "")
  if(RBL_SANITIZE)
    set(RBL_SERVE_ROAD_STEP 4)
  endif()
  add_test(NAME serve_ribbons COMMAND ${RBL_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/serve_common.py ribbons
           $<TARGET_FILE:ribbonlap_cli> ${PROJECT_SOURCE_DIR} ${RBL_SERVE_WORK} ${RBL_SERVE_ROAD_STEP})
  add_test(NAME serve_api COMMAND ${RBL_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/serve_api.py
           $<TARGET_FILE:ribbonlap_cli> ${PROJECT_SOURCE_DIR} ${RBL_SERVE_WORK})
  add_test(NAME serve_browser COMMAND ${RBL_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/serve_browser.py
           $<TARGET_FILE:ribbonlap_cli> ${PROJECT_SOURCE_DIR} ${RBL_SERVE_WORK})
  set_tests_properties(serve_ribbons PROPERTIES FIXTURES_SETUP serve_ribbons TIMEOUT 900)
  set_tests_properties(serve_api serve_browser PROPERTIES FIXTURES_REQUIRED serve_ribbons TIMEOUT 1200
                       SKIP_RETURN_CODE 77 ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
  add_test(NAME cli_errors COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors.sh $<TARGET_FILE:ribbonlap_cli>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_errors)
endif()
rbl_test(test_telemetry test_telemetry.c rbl_sim)
if(RBL_BUILD_CLI)
  add_test(NAME plots_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plots_check.sh $<TARGET_FILE:ribbonlap_cli>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/plots_check)
endif()
# (not in the sanitizer build: an uninstrumented consumer cannot load the ASan-instrumented library)
if(NOT RBL_SANITIZE)
  add_test(NAME install_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh ${PROJECT_BINARY_DIR}
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install_check)
endif()
