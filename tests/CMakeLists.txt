foreach(sub engine apps hw_bridge models/world models/ball models/arm plugins/primitives plugins/kinematics plugins/estimation plugins/player viewer)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
# Learning agents (issue 7).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/plugins/learning/CMakeLists.txt)
  add_subdirectory(plugins/learning)
endif()
