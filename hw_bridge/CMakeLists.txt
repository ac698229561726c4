# hw_bridge: the hardware bridge (issue 8).
#   ttsim_hwb_proto: the wire protocol's messages (proto/hw_bridge.proto).
#   ttsim_hw_bridge: framing, transports, fault proxy, safety shield, the robot-side agent,
#                    the host session and the bridge arm (an ArmInterface). No Simbody.
#   ttsim_hw_emulator: the agent's Simbody plant (links the simulated WAM).
#   wam_emulator:    the robot side for loopback sessions.
add_library(ttsim_hwb_proto STATIC proto/hw_bridge.proto)
target_link_libraries(ttsim_hwb_proto PUBLIC protobuf::libprotobuf)
target_include_directories(ttsim_hwb_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/proto ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET ttsim_hwb_proto LANGUAGE cpp IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/proto)

add_library(ttsim_hw_bridge STATIC
  wire.cc
  transport.cc
  fault_proxy.cc
  shield.cc
  agent.cc
  host.cc)
target_include_directories(ttsim_hw_bridge PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ttsim_hw_bridge PUBLIC ttsim_hwb_proto ttsim_engine ttsim_arm_params Eigen3::Eigen ZLIB::ZLIB)
ttsim_warnings(ttsim_hw_bridge)
target_sources(ttsim_hw_bridge PRIVATE bridge_arm.cc scenario_bridge.cc)
target_link_libraries(ttsim_hw_bridge PUBLIC ttsim_arm)

add_library(ttsim_hw_emulator STATIC emulator_plant.cc)
target_link_libraries(ttsim_hw_emulator PUBLIC ttsim_hw_bridge ttsim_arm)
ttsim_warnings(ttsim_hw_emulator)

add_executable(wam_emulator wam_emulator_main.cc)
target_link_libraries(wam_emulator PRIVATE ttsim_hw_emulator CLI11::CLI11)
ttsim_warnings(wam_emulator)
