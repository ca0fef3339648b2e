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
rbl_test(test_output test_output.c rbl_base)
rbl_test(test_vehicle test_vehicle.c rbl_vehicle)
rbl_test(test_road test_road.c rbl_road)
rbl_test(test_road_data test_road_data.c rbl_road)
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
  # the hostile-input battery (tests/hostile/cases_*.sh) and the output transactions end to end
  add_test(NAME hostile COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile.sh $<TARGET_FILE:ribbonlap_cli>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/hostile)
  add_test(NAME output_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/output_check.sh $<TARGET_FILE:ribbonlap_cli>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/output_check)
  # valgrind on a lap, a short optimisation and a boundary check along the wall: 0 errors, 0 bytes definitely
  # lost. Not under the sanitizers (valgrind cannot run them); 'cmake --build . --target memcheck' on demand.
  if(NOT RBL_SANITIZE)
    add_test(NAME memcheck COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/memcheck.sh $<TARGET_FILE:ribbonlap_cli>
             ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/memcheck)
    set_tests_properties(memcheck PROPERTIES LABELS memcheck SKIP_RETURN_CODE 77)
  endif()
  add_custom_target(memcheck COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/memcheck.sh $<TARGET_FILE:ribbonlap_cli>
                    ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/memcheck
                    DEPENDS ribbonlap_cli USES_TERMINAL COMMENT "valgrind memcheck: lap, short optimisation, check")
endif()
# the fuzz harnesses' regression inputs and seeds, replayed in every build (tests/fuzz/CMakeLists.txt)
add_subdirectory(fuzz)
if(RBL_BUILD_CLI)
  # hostile inputs of issues 15 and 20: exit 2, one line naming the file or key, nothing written
  add_test(NAME hostile_inputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile_inputs.sh $<TARGET_FILE:ribbonlap_cli>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/hostile_inputs)
  set_tests_properties(hostile_inputs PROPERTIES TIMEOUT 1500)
  if(RBL_SANITIZE)
    set_tests_properties(hostile_inputs PROPERTIES ENVIRONMENT "RBL_HOSTILE_QUICK=1")
  endif()
endif()
if(RBL_BUILD_CLI)
  add_test(NAME lap_cases COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lap_cases.sh $<TARGET_FILE:ribbonlap_cli>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/lap_cases)
endif()
rbl_test(test_telemetry test_telemetry.c rbl_sim)
rbl_test(test_sweep test_sweep.c rbl_sim)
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

# tests/consumer's programs built in-tree against ribbonlap::ribbonlap: <ribbonlap/...> from the build tree's
# staged headers and the shared library, as a project that adds ribbonlap with add_subdirectory would. The
# Mugello Level-1 centreline lap is the README's 136.56 s. (Not in the sanitizer build: the road build alone
# takes 40 s there, and install_check is the exact comparison.)
if(NOT RBL_SANITIZE)
  foreach(lang c cpp)
    add_executable(intree_lap_${lang} consumer/lap.${lang})
    target_link_libraries(intree_lap_${lang} PRIVATE ribbonlap::ribbonlap rbl_flags)
    add_test(NAME intree_lap_${lang}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/expect_lap.sh 136.56 0.05 $<TARGET_FILE:intree_lap_${lang}>
                     ${PROJECT_SOURCE_DIR}/examples/data/mugello/mugello_left_3d.kml
                     ${PROJECT_SOURCE_DIR}/examples/data/mugello/mugello_right_3d.kml
                     ${PROJECT_SOURCE_DIR}/examples/vehicles/supersport.yaml)
  endforeach()
endif()

# The API reference (cmake/RibbonlapDocs.cmake) builds without one Doxygen warning: every public declaration,
# struct member and header is documented. Skipped, saying so, where doxygen is not installed
# (.ci/setup-deps installs it). Once per configuration is enough: not in the sanitizer build.
if(NOT RBL_SANITIZE)
  if(RBL_DOXYGEN)
    add_test(NAME api_docs COMMAND ${RBL_DOXYGEN} ${RBL_DOCS_DIR}/Doxyfile WORKING_DIRECTORY ${RBL_DOCS_DIR})
  else()
    add_test(NAME api_docs COMMAND bash -c "echo 'api_docs: skipped: doxygen is not installed (apt-get install doxygen)'; exit 77")
    set_tests_properties(api_docs PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endif()

# the sweep and sensitivity commands end to end; MPI with 2 ranks when built with it (not under the
# sanitizers: OpenMPI's own allocations would be reported as leaks)
if(RBL_BUILD_CLI)
  set(RBL_TEST_MPIEXEC none)
  if(RBL_HAVE_MPI AND MPIEXEC_EXECUTABLE AND NOT RBL_SANITIZE)
    set(RBL_TEST_MPIEXEC ${MPIEXEC_EXECUTABLE})
  endif()
  add_test(NAME sweep_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_check.sh $<TARGET_FILE:ribbonlap_cli>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/sweep_check ${RBL_TEST_MPIEXEC})
  set_tests_properties(sweep_check PROPERTIES TIMEOUT 900)
endif()
