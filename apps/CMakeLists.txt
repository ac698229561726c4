# The ttsim command-line app.
add_library(ttsim_app STATIC builder.cc primitive_run.cc)
target_link_libraries(ttsim_app PUBLIC ttsim_engine ttsim_world ttsim_plugins_builtin ttsim_primitives)
ttsim_warnings(ttsim_app)

add_executable(ttsim ttsim_main.cc)
target_link_libraries(ttsim PRIVATE ttsim_app CLI11::CLI11)
ttsim_warnings(ttsim)
