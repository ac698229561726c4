# ttsim_ball: the true ball (CVODE flight, contacts, FCL audit), ITTF geometry, serve
# models and cameras.
add_library(ttsim_ball STATIC
  geometry.cc
  contact.cc
  racket.cc
  ccd_audit.cc
  ball_model.cc
  serve.cc
  camera.cc)
target_include_directories(ttsim_ball PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ttsim_ball PUBLIC ttsim_engine ttsim_proto Eigen3::Eigen
                      PRIVATE SUNDIALS::cvode fcl)
ttsim_warnings(ttsim_ball)
