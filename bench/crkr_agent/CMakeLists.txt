# The CrKR agent's per-trial set-up (net crossing, CrKR draw at n = 1000, stroke generation with
# its checks) as ratios against CrKR's add at n = 1000, measured in the same run.
add_executable(bench_crkr_agent crkr_agent_bench.cc)
target_link_libraries(bench_crkr_agent PRIVATE ttsim_crkr_agent ttsim_arm_params benchmark::benchmark)
ttsim_warnings(bench_crkr_agent)
