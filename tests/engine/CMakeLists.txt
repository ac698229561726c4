ttsim_test(engine_time_test SOURCES time_test.cc LIBS ttsim_engine)
ttsim_test(engine_rng_test SOURCES rng_test.cc LIBS ttsim_engine)
ttsim_test(engine_simulation_test SOURCES simulation_test.cc LIBS ttsim_engine)
ttsim_test(engine_scenario_test SOURCES scenario_test.cc LIBS ttsim_engine)
target_compile_definitions(engine_scenario_test PRIVATE
  TTSIM_BAD_SCENARIOS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/bad_scenarios"
  TTSIM_DEFAULT_SCENARIO_FILE="${PROJECT_SOURCE_DIR}/scenarios/default.pbtxt")
ttsim_test(engine_recorder_test SOURCES recorder_test.cc LIBS ttsim_engine)
ttsim_test(engine_pacer_test SOURCES pacer_test.cc LIBS ttsim_engine)

# External plugins built by the tests, loaded through the C entry point.
add_library(test_counter_plugin MODULE plugins/counter_plugin.c)
target_include_directories(test_counter_plugin PRIVATE ${PROJECT_SOURCE_DIR})
add_library(test_wrong_abi_plugin MODULE plugins/counter_plugin.c)
target_include_directories(test_wrong_abi_plugin PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(test_wrong_abi_plugin PRIVATE TTSIM_TEST_WRONG_ABI)
ttsim_test(engine_plugin_test SOURCES plugin_test.cc LIBS ttsim_engine ttsim_world)
add_dependencies(engine_plugin_test test_counter_plugin test_wrong_abi_plugin)
target_compile_definitions(engine_plugin_test PRIVATE
  TTSIM_COUNTER_PLUGIN="$<TARGET_FILE:test_counter_plugin>"
  TTSIM_WRONG_ABI_PLUGIN="$<TARGET_FILE:test_wrong_abi_plugin>")
ttsim_test(engine_study_test SOURCES study_test.cc LIBS ttsim_app)
ttsim_test(engine_progress_test SOURCES progress_test.cc LIBS ttsim_engine)
ttsim_test(engine_sweep_test SOURCES sweep_test.cc LIBS ttsim_app)
