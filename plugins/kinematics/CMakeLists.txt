# ttsim_kinematics: WAM forward/inverse kinematics and Jacobian in Eigen only.
add_library(ttsim_kinematics STATIC wam_kinematics.cc)
target_include_directories(ttsim_kinematics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ttsim_kinematics PUBLIC Eigen3::Eigen)
# Lets tests forbid heap allocation around the Eigen code (Eigen::internal::set_is_malloc_allowed).
target_compile_definitions(ttsim_kinematics PUBLIC EIGEN_RUNTIME_NO_MALLOC)
ttsim_warnings(ttsim_kinematics)

# ttsim_kinematics_proto: the kinematic parameters from an arm parameter message.
add_library(ttsim_kinematics_proto STATIC wam_kinematics_proto.cc)
target_link_libraries(ttsim_kinematics_proto PUBLIC ttsim_kinematics ttsim_proto)
ttsim_warnings(ttsim_kinematics_proto)
