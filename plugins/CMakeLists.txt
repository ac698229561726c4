# Submodules of the robot's side, each its own library (added as they land).
foreach(sub primitives kinematics estimation player builtin)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
