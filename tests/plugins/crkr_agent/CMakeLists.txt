ttsim_test(crkr_agent_test
  SOURCES crkr_agent_test.cc crkr_supervisor_test.cc
  LIBS ttsim_crkr_agent ttsim_world ttsim_plugins_builtin ttsim_app)
