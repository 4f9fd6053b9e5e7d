# One library per domain (no DDS inside) plus a thin process adapter beside it.
# Order matters: common first, domains after, each may use the ones before it.
foreach(dir common road vehicle occupant evaluator sensors)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
