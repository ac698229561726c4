ttsim_test(hw_bridge_fault_matrix_test SOURCES fault_matrix_test.cc LIBS ttsim_hw_bridge)
target_include_directories(hw_bridge_fault_matrix_test PRIVATE ${PROJECT_SOURCE_DIR})
ttsim_test(hw_bridge_arm_test SOURCES bridge_arm_test.cc LIBS ttsim_hw_emulator)
target_include_directories(hw_bridge_arm_test PRIVATE ${PROJECT_SOURCE_DIR})
# The slower real-time suite on loopback sockets against the wam_emulator process.
add_executable(hw_bridge_loopback_test loopback_test.cc)
target_link_libraries(hw_bridge_loopback_test PRIVATE ttsim_hw_bridge GTest::gtest_main)
target_include_directories(hw_bridge_loopback_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(hw_bridge_loopback_test PRIVATE TTSIM_WAM_EMULATOR="$<TARGET_FILE:wam_emulator>")
ttsim_warnings(hw_bridge_loopback_test)
add_dependencies(hw_bridge_loopback_test wam_emulator)
gtest_discover_tests(hw_bridge_loopback_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS realtime)
ttsim_test(hw_bridge_protocol_test SOURCES protocol_test.cc LIBS ttsim_hw_bridge)
target_include_directories(hw_bridge_protocol_test PRIVATE ${PROJECT_SOURCE_DIR})
# A short paced session through the CLI (wam_emulator + ttsim run + ttsim replay).
add_test(NAME hw_bridge_cli_session
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hil_session_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(hw_bridge_cli_session PROPERTIES TIMEOUT 120 LABELS realtime)
# The 60 s session's full world (player, EKF, cameras) over an in-process Simbody agent on
# manual time: deterministic, so the live session's limit excursions are reproduced offline.
ttsim_test(hw_bridge_world_test SOURCES world_session_test.cc
           LIBS ttsim_hw_emulator ttsim_world ttsim_plugins_builtin)
target_include_directories(hw_bridge_world_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(hw_bridge_world_test PRIVATE TTSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
