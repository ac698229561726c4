ttsim_test(learning_test
  SOURCES
    crkr_test.cc
    bayesian_regression_test.cc
    gating_test.cc
    momp_test.cc
    agent_state_test.cc
    momp_study_test.cc
  LIBS ttsim_learning)

# P4 at the kinematic level: CrKR with the WAM's forward kinematics (nominal parameters).
ttsim_test(learning_crkr_p4_test
  SOURCES crkr_table_tennis_test.cc
  LIBS ttsim_learning ttsim_kinematics_proto ttsim_arm_params)
