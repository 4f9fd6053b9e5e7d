# Common code: time, errors, configuration loading (no physics), plus the DDS transport and the
# lockstep runtime, the scenario and run description, and the component process host
# (subfolders, added when present).
add_library(busride_common STATIC src/cpu_affinity.cpp src/error.cpp src/process.cpp src/text_config.cpp)
target_include_directories(busride_common PUBLIC include)
target_link_libraries(busride_common PUBLIC protobuf::libprotobuf)
busride_warnings(busride_common)

foreach(dir linear stage dds runtime scenario component)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
