# ttsim_plugins_builtin: the registry of built-in plugins.
add_library(ttsim_plugins_builtin STATIC
  builtin.cc
  landing_map.cc
  rally.cc)
target_link_libraries(ttsim_plugins_builtin PUBLIC ttsim_engine ttsim_world ttsim_estimation ttsim_player ttsim_momp_agent)
ttsim_warnings(ttsim_plugins_builtin)
