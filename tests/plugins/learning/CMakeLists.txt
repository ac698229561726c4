ttsim_test(learning_test
  SOURCES
    crkr_test.cc
    bayesian_regression_test.cc
    gating_test.cc
    momp_test.cc
    agent_state_test.cc
  LIBS ttsim_learning)
