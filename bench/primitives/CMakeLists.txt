# Per-tick cost of a 7-DoF primitive and imitation cost per demonstration, reported as ratios
# against a baseline measured in the same run (bench_primitives prints them after the table).
add_executable(bench_primitives primitives_bench.cc)
target_link_libraries(bench_primitives PRIVATE ttsim_primitives benchmark::benchmark)
ttsim_warnings(bench_primitives)
