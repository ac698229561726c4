add_test(NAME cli_contract
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:ttsim> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/cli_work)
set_tests_properties(cli_contract PROPERTIES TIMEOUT 600)
add_test(NAME sweep_local_and_slurm
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.sh $<TARGET_FILE:ttsim> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/sweep_work)
set_tests_properties(sweep_local_and_slurm PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
ttsim_test(movement_library_test SOURCES movement_library_test.cc LIBS ttsim_app)
