# One folder per component: its domain library (no DDS), its stage (stage/: the step function the
# in-process chain and the process share; no DDS) and its process adapter (component/: DDS).
# Common first; the domains after it (a component may link another domain's library, e.g. the
# road process reads the vehicle's tyre positions).
foreach(dir common road vehicle occupant evaluator sensors)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
