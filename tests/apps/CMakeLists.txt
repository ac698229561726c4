add_test(NAME cli_contract
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:ttsim> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/cli_work)
set_tests_properties(cli_contract PROPERTIES TIMEOUT 600)
