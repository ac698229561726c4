add_executable(arm_bench arm_bench.cc)
target_link_libraries(arm_bench PRIVATE ttsim_arm ttsim_kinematics_proto benchmark::benchmark)
ttsim_warnings(arm_bench)
