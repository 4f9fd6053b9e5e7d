# Common code: time, errors, configuration loading (no physics), plus the DDS transport and the
# lockstep runtime, the scenario and run description, and the component process host
# (subfolders, added when present).
add_library(busride_common STATIC src/config_dir.cpp src/cpu_affinity.cpp src/error.cpp
                                  src/process.cpp src/text_config.cpp src/vendor_code.cpp)
target_include_directories(busride_common PUBLIC include)
# config_dir(): the source tree's configs/ for a build tree; an installed executable finds the
# installed copy relative to itself (bin/ -> share/busride/configs).
file(RELATIVE_PATH BUSRIDE_INSTALLED_CONFIG_DIR
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR} ${CMAKE_INSTALL_PREFIX}/${BUSRIDE_INSTALL_CONFIG_DIR})
target_compile_definitions(busride_common PRIVATE
  BUSRIDE_BUILD_CONFIG_DIR="${BUSRIDE_CONFIG_DIR}"
  BUSRIDE_INSTALLED_CONFIG_DIR="${BUSRIDE_INSTALLED_CONFIG_DIR}")
target_link_libraries(busride_common PUBLIC protobuf::libprotobuf)
busride_warnings(busride_common)

foreach(dir linear stage dds runtime scenario component)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
