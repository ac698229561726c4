# Cost of full trials (serve to landing) of the default scenario and of its parts, as
# multiples of real time and as ratios against a baseline measured in the same run.
add_executable(bench_trial trial_bench.cc)
target_link_libraries(bench_trial PRIVATE ttsim_app benchmark::benchmark)
ttsim_warnings(bench_trial)
