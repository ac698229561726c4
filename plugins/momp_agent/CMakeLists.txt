# ttsim_momp_agent: the MoMP agent plugin (issue 7): a movement library's strokes mixed by the
# gating network, generalised to the analytic planner's meta-parameters, on the world's arm.
# Eigen only (no Simbody headers): the arm is reached through models/arm/arm_interface.h.
add_library(ttsim_momp_agent STATIC
  mixed_stroke.cc
  momp_agent.cc)
target_include_directories(ttsim_momp_agent PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ttsim_momp_agent PUBLIC ttsim_player ttsim_learning ttsim_primitives ttsim_crkr_agent
  ttsim_engine ttsim_arm Eigen3::Eigen)
ttsim_warnings(ttsim_momp_agent)
