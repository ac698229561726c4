# ttsim_world: the stage-1 world — ballistic ball, launcher, referee, table geometry.
add_library(ttsim_world STATIC
  ballistic_ball.cc
  launcher.cc
  referee.cc
  tracer.cc
  world.cc)
target_link_libraries(ttsim_world PUBLIC ttsim_engine)
ttsim_warnings(ttsim_world)
