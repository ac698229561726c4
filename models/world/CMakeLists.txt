# ttsim_world: composes the world — launcher, the Simbody arm, the CVODE ball, cameras, referee, tracer.
add_library(ttsim_world STATIC
  launcher.cc
  oracle.cc
  referee.cc
  tracer.cc
  world.cc)
target_link_libraries(ttsim_world PUBLIC ttsim_engine ttsim_ball ttsim_arm)
ttsim_warnings(ttsim_world)
