ttsim_test(ttsim_ball_test
  SOURCES ball_flight_test.cc ball_contact_test.cc ball_racket_test.cc ball_invariance_test.cc serve_test.cc camera_test.cc
  LIBS ttsim_ball)
