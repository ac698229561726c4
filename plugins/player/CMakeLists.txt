# ttsim_player: the analytic (biomimetic) player — return planning, hitting plan, quintic
# stages — and its agent plugin. Eigen only (no Simbody headers): the arm is reached through
# models/arm/arm_interface.h.
add_library(ttsim_player STATIC
  return_planner.cc
  stroke.cc
  stroke_finish.cc
  robot_table.cc
  court.cc
  analytic_player.cc)
target_include_directories(ttsim_player PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ttsim_player PUBLIC ttsim_engine ttsim_arm ttsim_kinematics_proto Eigen3::Eigen)
ttsim_warnings(ttsim_player)
