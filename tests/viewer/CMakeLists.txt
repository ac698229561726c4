# Browser tests of the HTML report (issue 9): `ttsim run` makes runs, `ttsim report` writes
# their pages, and report_test.mjs opens each from a file:// URL in Debian's headless Chromium
# (playwright-core from the viewer's npm packages). Screenshots land in
# ${CMAKE_CURRENT_BINARY_DIR}/artifacts.
add_executable(viewer_log_dump log_dump.cc)
target_link_libraries(viewer_log_dump PRIVATE ttsim_engine ttsim_arm)
ttsim_warnings(viewer_log_dump)
add_executable(viewer_racket_fixture racket_fixture.cc)
target_link_libraries(viewer_racket_fixture PRIVATE ttsim_engine)
ttsim_warnings(viewer_racket_fixture)
add_executable(viewer_agent_fixture agent_fixture.cc)
target_link_libraries(viewer_agent_fixture PRIVATE ttsim_engine)
ttsim_warnings(viewer_agent_fixture)

find_program(TTSIM_CHROMIUM chromium PATHS /usr/bin)
add_test(NAME viewer_report_browser
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_tests.sh
          $<TARGET_FILE:ttsim> $<TARGET_FILE:viewer_log_dump> $<TARGET_FILE:viewer_racket_fixture>
          $<TARGET_FILE:viewer_agent_fixture> ${TTSIM_VIEWER_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/artifacts ${PROJECT_SOURCE_DIR} ${TTSIM_CHROMIUM})
set_tests_properties(viewer_report_browser PROPERTIES TIMEOUT 400 LABELS browser)
