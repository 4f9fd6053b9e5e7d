# busride_orchestration: scenarios, the in-process chain, the lockstep orchestrator, sweeps and
# results. Every src/*.cpp is part of it.
file(GLOB BUSRIDE_ORCHESTRATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(busride_orchestration STATIC ${BUSRIDE_ORCHESTRATION_SOURCES})
target_include_directories(busride_orchestration PUBLIC include)
busride_warnings(busride_orchestration)
target_compile_definitions(busride_orchestration PRIVATE BUSRIDE_CONFIG_DIR="${BUSRIDE_CONFIG_DIR}")
target_link_libraries(busride_orchestration PUBLIC busride_common busride_linear busride_road
  busride_vehicle busride_occupant busride_config_proto Eigen3::Eigen spdlog::spdlog fmt::fmt)
foreach(lib busride_evaluator busride_dds busride_runtime busride_sensors)
  if(TARGET ${lib})
    target_link_libraries(busride_orchestration PUBLIC ${lib})
  endif()
endforeach()
