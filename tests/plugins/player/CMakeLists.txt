ttsim_test(player_test
  SOURCES return_planner_test.cc stroke_test.cc rally_test.cc
  LIBS ttsim_player ttsim_ball ttsim_world ttsim_plugins_builtin ttsim_app)
ttsim_test(stroke_finish_test
  SOURCES stroke_finish_test.cc
  LIBS ttsim_player)
