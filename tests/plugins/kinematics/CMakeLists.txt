ttsim_test(kinematics_test
  SOURCES wam_kinematics_test.cc fast_loop_test.cc
  LIBS ttsim_kinematics_proto ttsim_arm_params)
