# Project-wide helpers.

# ttsim_warnings(target): the project's warning set, applied to our own code only
# (third-party headers arrive as -isystem through their imported targets).
function(ttsim_warnings target)
  target_compile_options(${target} PRIVATE ${TTSIM_WARN_FLAGS})
endfunction()

# ttsim_embed_text(out_var symbol file): generates a .cc defining
# `extern const char symbol[]` with the file's bytes, so a scenario can be compiled in.
function(ttsim_embed_text out_var symbol file)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${symbol}.cc)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${file} -DOUT=${out} -DSYMBOL=${symbol}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${file} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    VERBATIM)
  set(${out_var} ${out} PARENT_SCOPE)
endfunction()

# ttsim_test(name SOURCES... LIBS...): one GoogleTest executable, discovered by ctest.
function(ttsim_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
  ttsim_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
