# Built only with -DTTSIM_BUILD_FUZZ=ON and clang (see README, development notes).
add_executable(scenario_fuzz scenario_fuzz.cc)
target_link_libraries(scenario_fuzz PRIVATE ttsim_engine)
target_compile_options(scenario_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(scenario_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
