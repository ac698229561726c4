ttsim_test(momp_agent_test
  SOURCES momp_agent_test.cc
  LIBS ttsim_momp_agent ttsim_plugins_builtin ttsim_app)
