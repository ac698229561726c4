ttsim_test(models_world_test SOURCES world_test.cc LIBS ttsim_world)
