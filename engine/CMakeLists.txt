# ttsim_engine: time, events, the co-simulation master, RNG, scenarios, plugins, recorder,
# replay, pacer. Depends on protobuf, OpenSSL (SHA-256) and zlib (CRC-32) only.

set(TTSIM_PROTOS proto/scenario.proto proto/messages.proto proto/log.proto)
# Schemas of later modules (ball, arm, primitives, ...) join the same library as they land.
foreach(p sweep ball arm primitives estimation player momp_agent crkr_agent)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/proto/${p}.proto)
    list(APPEND TTSIM_PROTOS proto/${p}.proto)
  endif()
endforeach()
# Learning agents' snapshot state (issue 7); separate so the list above can grow without conflict.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/proto/learning.proto)
  list(APPEND TTSIM_PROTOS proto/learning.proto)
endif()
add_library(ttsim_proto STATIC ${TTSIM_PROTOS})
target_link_libraries(ttsim_proto PUBLIC protobuf::libprotobuf)
target_include_directories(ttsim_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET ttsim_proto LANGUAGE cpp APPEND_PATH)

ttsim_embed_text(DEFAULT_SCENARIO_CC kTtsimDefaultScenario ${PROJECT_SOURCE_DIR}/scenarios/default.pbtxt)
ttsim_embed_text(DEFAULTS_LAYER_CC kTtsimDefaultsLayer ${PROJECT_SOURCE_DIR}/scenarios/defaults.pbtxt)

add_library(ttsim_engine STATIC
  time.cc
  rng.cc
  sha256.cc
  simulation.cc
  scenario.cc
  plugin_registry.cc
  recorder.cc
  study.cc
  sweep.cc
  files.cc
  pacer.cc
  progress.cc
  ${DEFAULT_SCENARIO_CC}
  ${DEFAULTS_LAYER_CC})
target_include_directories(ttsim_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ttsim_engine PUBLIC ttsim_proto OpenSSL::Crypto ZLIB::ZLIB ${CMAKE_DL_LIBS} Threads::Threads)
ttsim_warnings(ttsim_engine)

# Versions and flags recorded in every run manifest.
configure_file(build_info.h.in ${CMAKE_CURRENT_BINARY_DIR}/engine_build_info.h @ONLY)
target_include_directories(ttsim_engine PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
