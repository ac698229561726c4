add_executable(bench_ball bench_ball.cc)
target_link_libraries(bench_ball PRIVATE ttsim_ball ttsim_estimation benchmark::benchmark)
ttsim_warnings(bench_ball)
