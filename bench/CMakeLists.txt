foreach(sub engine ball arm primitives trial)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()

# Learning agents (issue 7).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/learning/CMakeLists.txt)
  add_subdirectory(learning)
endif()
