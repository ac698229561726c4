# Submodules of the robot's side, each its own library (added as they land).
foreach(sub primitives kinematics estimation player)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
# Learning agents (issue 7): CrKR, the MoMP gating network and policy.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/learning/CMakeLists.txt)
  add_subdirectory(learning)
endif()
# Agents built on the learning library (issue 7), then the built-in registry that lists them all.
foreach(sub momp_agent crkr_agent builtin)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
