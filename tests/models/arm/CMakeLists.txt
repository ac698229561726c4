ttsim_test(arm_model_test
  SOURCES arm_params_test.cc wam_plant_test.cc transmission_test.cc rigid_body_test.cc
  LIBS ttsim_arm ttsim_kinematics_proto)
ttsim_test(sim_arm_test
  SOURCES sim_arm_test.cc arm_interface_test.cc
  LIBS ttsim_arm ttsim_kinematics_proto)
