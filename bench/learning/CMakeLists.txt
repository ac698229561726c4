# MoMP control tick and per-movement set-up for L = 25 and L = 300, CrKR update / prediction /
# batch refit at n = 1000, as ratios against a baseline measured in the same run
# (bench_learning prints them after the table).
add_executable(bench_learning learning_bench.cc)
target_link_libraries(bench_learning PRIVATE ttsim_learning benchmark::benchmark)
ttsim_warnings(bench_learning)
