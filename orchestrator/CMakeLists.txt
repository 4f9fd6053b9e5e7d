# Orchestration only, grouped by job; every component's physics, stage and process live in
# services/<name>/. Dependencies run one way: cli → orchestration → services → services/common.
#   chain/        the in-process chain runner (`busride simulate`, the sweep's in-process executor)
#   distributed/  the distributed run: spawn or connect to the components, coordinate, collect
#   farm/         studies, sweeps, shards, merge, results files
#   report/       the HTML report of a sweep
#   optim/        design parameters by path, `busride optimize` and `busride calibrate` (NLopt)
#   monitor/      the live view in the browser (`--monitor`): its own library, busride_monitor,
#                 an HTTP server with no DDS that the run and the sweep hand snapshots
# They form one library, busride_orchestration (the farm writes the report, the report reads
# the farm's results).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # libcpp-httplib-dev
add_library(busride_monitor STATIC monitor/src/monitor_server.cpp monitor/src/monitor_pages.cpp)
target_include_directories(busride_monitor PUBLIC monitor/include)
busride_warnings(busride_monitor)
target_link_libraries(busride_monitor PUBLIC busride_common nlohmann_json::nlohmann_json
  Threads::Threads PRIVATE PkgConfig::HTTPLIB)

set(BUSRIDE_ORCHESTRATION_GROUPS chain distributed farm report optim)
set(BUSRIDE_ORCHESTRATION_SOURCES "")
foreach(group ${BUSRIDE_ORCHESTRATION_GROUPS})
  file(GLOB group_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${group}/src/*.cpp)
  list(APPEND BUSRIDE_ORCHESTRATION_SOURCES ${group_sources})
endforeach()
add_library(busride_orchestration STATIC ${BUSRIDE_ORCHESTRATION_SOURCES})
foreach(group ${BUSRIDE_ORCHESTRATION_GROUPS})
  target_include_directories(busride_orchestration PUBLIC ${group}/include)
endforeach()
busride_warnings(busride_orchestration)
target_compile_definitions(busride_orchestration PRIVATE BUSRIDE_CONFIG_DIR="${BUSRIDE_CONFIG_DIR}")
target_link_libraries(busride_orchestration PUBLIC
  busride_road_stage busride_vehicle_stage busride_occupant_stage busride_evaluator_stage
  busride_sensors_stage busride_component_host busride_evaluator_component
  busride_config_proto busride_monitor Eigen3::Eigen spdlog::spdlog fmt::fmt
  nlohmann_json::nlohmann_json ${NLOPT_LIBRARIES})

# FMU export (its own libraries: the FMU's runtime links no orchestration, no DDS, no protobuf).
add_subdirectory(fmu)

# The `busride` command-line tool. Each subcommand lives in cli/cmd_<name>.cpp and registers
# itself (see cli/command.hpp), so adding a subcommand needs no edit of main.cpp.
file(GLOB BUSRIDE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(busride ${BUSRIDE_CLI_SOURCES})
busride_warnings(busride)
target_include_directories(busride PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(busride PRIVATE BUSRIDE_CONFIG_DIR="${BUSRIDE_CONFIG_DIR}")
target_link_libraries(busride PRIVATE busride_orchestration busride_fmu_export
  busride_road_component busride_vehicle_component busride_occupant_component
  busride_evaluator_component busride_sensors_component
  CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt Threads::Threads)
set_property(SOURCE cli/main.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  BUSRIDE_VERSION="${PROJECT_VERSION}" BUSRIDE_GIT_DESCRIBE="${BUSRIDE_GIT_DESCRIBE}")
install(TARGETS busride RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
