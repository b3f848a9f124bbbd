# Unit tests mirror the module folders: tests/<module>/<subject>_test.cpp.
foreach(module rigs sim capture carve skeleton icp studio_app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
add_subdirectory(calibration)
add_subdirectory(keying)
add_subdirectory(distributed)
