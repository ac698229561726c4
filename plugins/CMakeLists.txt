# Submodules of the robot's side, each its own library (added as they land).
foreach(sub primitives kinematics estimation player builtin)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
# Learning agents (issue 7): CrKR, the MoMP gating network and policy.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/learning/CMakeLists.txt)
  add_subdirectory(learning)
endif()
add_subdirectory(crkr_agent)  # the CrKR agent "crkr_player" (issue 7)
