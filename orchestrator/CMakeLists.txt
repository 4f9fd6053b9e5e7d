# The `busride` command-line tool. Each subcommand lives in cli/cmd_<name>.cpp and registers
# itself (see cli/command.hpp), so adding a subcommand needs no edit of main.cpp.
foreach(dir lib)  # the library first so the executable below can link it
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

file(GLOB BUSRIDE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(busride ${BUSRIDE_CLI_SOURCES})
busride_warnings(busride)
target_include_directories(busride PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(busride PRIVATE BUSRIDE_CONFIG_DIR="${BUSRIDE_CONFIG_DIR}")
# Every domain library that exists is linked; subcommands use what they need.
foreach(lib busride_common busride_linear busride_road busride_vehicle busride_occupant
            busride_evaluator busride_sensors busride_simulation busride_dds busride_runtime
            busride_orchestration)
  if(TARGET ${lib})
    target_link_libraries(busride PRIVATE ${lib})
  endif()
endforeach()
target_link_libraries(busride PRIVATE CLI11::CLI11 spdlog::spdlog fmt::fmt Threads::Threads)

