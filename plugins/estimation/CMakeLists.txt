# ttsim_estimation: the robot's ball estimator (EKF) and hitting-point predictor. Reads only
# CameraFrame messages; never links the true ball (ttsim_ball).
add_library(ttsim_estimation STATIC ball_ekf.cc ball_estimator.cc)
target_include_directories(ttsim_estimation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ttsim_estimation PUBLIC ttsim_engine ttsim_proto Eigen3::Eigen)
ttsim_warnings(ttsim_estimation)
