# Submodules of the world model, each its own library (added as they land).
foreach(sub world ball arm)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
