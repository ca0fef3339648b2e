# The bundled examples, run by CTest so that the README's commands cannot rot.
if(RBL_BUILD_CLI)
  add_test(NAME example_main_job
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/main_job.sh $<TARGET_FILE:ribbonlap_cli> ${CMAKE_CURRENT_BINARY_DIR}/main_job)
  set_tests_properties(example_main_job PROPERTIES ENVIRONMENT "RBL_QUICK=1" TIMEOUT 1200)
  add_test(NAME example_envelope
           COMMAND $<TARGET_FILE:ribbonlap_cli> envelope --vehicle ${CMAKE_CURRENT_SOURCE_DIR}/vehicles/supersport.yaml
                   --query 20,9.81,0 -o ${CMAKE_CURRENT_BINARY_DIR}/supersport_envelope.csv
                   --plot ${CMAKE_CURRENT_BINARY_DIR}/supersport_gg.png)
  set_tests_properties(example_envelope PROPERTIES PASS_REGULAR_EXPRESSION "\"limit_min\": \"stoppie\"")
endif()
if(RBL_BUILD_CLI)
  add_test(NAME example_study_2d_3d
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_job.sh $<TARGET_FILE:ribbonlap_cli> ${CMAKE_CURRENT_BINARY_DIR}/study)
  set_tests_properties(example_study_2d_3d PROPERTIES PASS_REGULAR_EXPRESSION "where 3D gains or loses")
endif()
if(RBL_BUILD_CLI)
  add_test(NAME example_telemetry
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/telemetry_job.sh $<TARGET_FILE:ribbonlap_cli> ${CMAKE_CURRENT_BINARY_DIR}/telemetry)
  set_tests_properties(example_telemetry PROPERTIES PASS_REGULAR_EXPRESSION "gains and losses by corner")
endif()
if(RBL_BUILD_CLI)
  add_test(NAME example_sweep
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_job.sh $<TARGET_FILE:ribbonlap_cli> ${CMAKE_CURRENT_BINARY_DIR}/sweep)
  set_tests_properties(example_sweep PROPERTIES PASS_REGULAR_EXPRESSION "1    tyres.mu_y")
endif()
