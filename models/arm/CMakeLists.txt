# The simulated Barrett WAM.
#   ttsim_arm_params: the parameter data file (wam7w.pbtxt), embedded, parsed and validated;
#                     the cable transmission (transmission.h, Eigen only).
#   ttsim_arm:        the plant (Eigen rigid-body chain, the default, or the Simbody model),
#                     computed-torque controller, safety, the engine model.
# Only wam_plant.cc includes Simbody.h (rigid_body.cc is Eigen only).

ttsim_embed_text(WAM7W_PARAMS_CC kTtsimWam7wParams ${CMAKE_CURRENT_SOURCE_DIR}/wam7w.pbtxt)
add_library(ttsim_arm_params STATIC arm_params.cc transmission.cc ${WAM7W_PARAMS_CC})
target_include_directories(ttsim_arm_params PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ttsim_arm_params PUBLIC ttsim_proto Eigen3::Eigen)
ttsim_warnings(ttsim_arm_params)

add_library(ttsim_arm STATIC
  arm_interface.cc
  trajectory.cc
  wam_plant.cc
  rigid_body.cc
  controller.cc
  table_guard.cc
  sim_arm.cc)
target_include_directories(ttsim_arm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ttsim_arm
  PUBLIC ttsim_arm_params ttsim_engine Eigen3::Eigen
  PRIVATE SimTKsimbody fcl)
# Lets tests forbid heap allocation around the Eigen code (Eigen::internal::set_is_malloc_allowed).
target_compile_definitions(ttsim_arm PUBLIC EIGEN_RUNTIME_NO_MALLOC)
ttsim_warnings(ttsim_arm)
