# The estimator library never links the true ball; its tests do, to generate camera frames
# from simulated serves and to score the predictions against the truth.
ttsim_test(ttsim_estimation_test
  SOURCES ball_ekf_test.cc ball_estimator_test.cc
  LIBS ttsim_estimation ttsim_ball)
