# ttsim_crkr_agent: the CrKR agent plugin "crkr_player" (IJRR 2013 §3.2, Appendix C): CrKR
# (plugins/learning) over the stroke meta-parameters, played with the analytic player's stroke
# generator (plugins/player). Eigen only; the arm through models/arm/arm_interface.h.
add_library(ttsim_crkr_agent STATIC crkr_agent.cc crkr_supervisor.cc)
target_include_directories(ttsim_crkr_agent PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ttsim_crkr_agent PUBLIC ttsim_learning ttsim_player ttsim_engine ttsim_arm)
ttsim_warnings(ttsim_crkr_agent)
