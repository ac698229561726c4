# ttsim_primitives: movement primitives (Ijspeert 2002, Kober 2010, Mülling 2013 hitting DMPs),
# imitation, segmentation, serialisation and the paper's primitive studies (Fig. 4, 5, Table 2).
# Eigen + the protos only: no Simbody, no engine simulation code.
add_library(ttsim_primitives STATIC
  phase.cc
  quintic.cc
  primitive.cc
  imitation.cc
  segmentation.cc
  stroke_library.cc
  stroke_synthesis.cc
  serialization.cc
  svg_plot.cc
  study.cc)
target_include_directories(ttsim_primitives PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ttsim_primitives PUBLIC ttsim_proto Eigen3::Eigen)
ttsim_warnings(ttsim_primitives)
