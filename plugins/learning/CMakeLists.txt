# ttsim_learning: the paper's learning components (IJRR 2013 §2.1–2.2, Algorithms 1–2,
# Appendices C–D): Cost-regularized Kernel Regression, linear Bayesian regression, the MoMP
# gating network and mixed policy, and their snapshot state. Eigen, the protos and the
# primitives only: no Simbody, no simulation.
add_library(ttsim_learning STATIC
  crkr.cc
  bayesian_regression.cc
  gating.cc
  momp.cc
  agent_state.cc
  momp_study.cc)
target_include_directories(ttsim_learning PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ttsim_learning PUBLIC ttsim_primitives ttsim_engine ttsim_proto Eigen3::Eigen)
ttsim_warnings(ttsim_learning)
