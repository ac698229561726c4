ttsim_test(engine_time_test SOURCES time_test.cc LIBS ttsim_engine)
ttsim_test(engine_rng_test SOURCES rng_test.cc LIBS ttsim_engine)
ttsim_test(engine_simulation_test SOURCES simulation_test.cc LIBS ttsim_engine)
ttsim_test(engine_scenario_test SOURCES scenario_test.cc LIBS ttsim_engine)
target_compile_definitions(engine_scenario_test PRIVATE
  TTSIM_BAD_SCENARIOS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/bad_scenarios"
  TTSIM_DEFAULT_SCENARIO_FILE="${PROJECT_SOURCE_DIR}/scenarios/default.pbtxt")
