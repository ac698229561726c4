# The ttsim command-line app.
add_library(ttsim_app STATIC builder.cc primitive_run.cc movement_library.cc)
target_link_libraries(ttsim_app PUBLIC ttsim_engine ttsim_world ttsim_plugins_builtin ttsim_primitives ttsim_learning ttsim_hw_bridge)
ttsim_warnings(ttsim_app)

add_executable(ttsim ttsim_main.cc)
target_link_libraries(ttsim PRIVATE ttsim_app CLI11::CLI11)
ttsim_warnings(ttsim)

# The report's page script and styles (issue 9): `npm ci` from viewer/package-lock.json in
# build/viewer (rerun only when the lock file changes), then viewer/build.mjs bundles three.js,
# uPlot and viewer/src into report_assets.cc, which is compiled into ttsim: a report never
# depends on where the build tree is.
find_program(TTSIM_NODE node REQUIRED)
find_program(TTSIM_NPM npm REQUIRED)
set(TTSIM_VIEWER_DIR ${CMAKE_BINARY_DIR}/viewer CACHE INTERNAL "npm packages of the report viewer")
set(viewer_src ${PROJECT_SOURCE_DIR}/viewer)
set(viewer_sources ${viewer_src}/src/main.js ${viewer_src}/src/curves.js ${viewer_src}/src/maps.js
    ${viewer_src}/src/usage.js ${viewer_src}/src/replay.js ${viewer_src}/src/arm.js ${viewer_src}/src/agent.js ${viewer_src}/src/report.css
    ${viewer_src}/src/template.html)
add_custom_command(
  OUTPUT ${TTSIM_VIEWER_DIR}/npm-ci.stamp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${TTSIM_VIEWER_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy ${viewer_src}/package.json ${viewer_src}/package-lock.json ${TTSIM_VIEWER_DIR}
  COMMAND ${TTSIM_NPM} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${TTSIM_VIEWER_DIR}/npm-ci.stamp
  DEPENDS ${viewer_src}/package.json ${viewer_src}/package-lock.json
  WORKING_DIRECTORY ${TTSIM_VIEWER_DIR}
  COMMENT "npm ci (viewer/package-lock.json)"
  VERBATIM)
add_custom_target(viewer_npm DEPENDS ${TTSIM_VIEWER_DIR}/npm-ci.stamp)
add_custom_command(
  OUTPUT ${TTSIM_VIEWER_DIR}/report_assets.cc ${TTSIM_VIEWER_DIR}/report_bundle.js
  COMMAND ${CMAKE_COMMAND} -E copy ${viewer_src}/build.mjs ${TTSIM_VIEWER_DIR}/build.mjs
  COMMAND ${TTSIM_NODE} ${TTSIM_VIEWER_DIR}/build.mjs ${viewer_src}/src ${TTSIM_VIEWER_DIR}
  DEPENDS ${TTSIM_VIEWER_DIR}/npm-ci.stamp ${viewer_src}/build.mjs ${viewer_sources}
  COMMENT "Bundling the report viewer (three.js, uPlot, viewer/src)"
  VERBATIM)
add_library(ttsim_report STATIC report.cc ${TTSIM_VIEWER_DIR}/report_assets.cc)
target_link_libraries(ttsim_report PUBLIC ttsim_app)
ttsim_warnings(ttsim_report)
target_link_libraries(ttsim PRIVATE ttsim_report)
