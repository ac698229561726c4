add_executable(engine_bench engine_bench.cc)
target_link_libraries(engine_bench PRIVATE ttsim_app benchmark::benchmark)
ttsim_warnings(engine_bench)
