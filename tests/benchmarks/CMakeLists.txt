# Benchmarks print figures (and ratios to a baseline measured in the same run); they never
# pass or fail on wall time. Each bench_<name>.cpp is one Google Benchmark executable, linked
# with every busride library that exists. Run them with scripts/bench.sh.
find_package(benchmark REQUIRED)
file(GLOB BUSRIDE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${BUSRIDE_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  busride_warnings(${name})
  foreach(lib busride_common busride_linear busride_road busride_vehicle busride_occupant
              busride_evaluator busride_sensors busride_simulation busride_dds busride_runtime
              busride_orchestration)
    if(TARGET ${lib})
      target_link_libraries(${name} PRIVATE ${lib})
    endif()
  endforeach()
  target_link_libraries(${name} PRIVATE benchmark::benchmark Threads::Threads)
  target_compile_definitions(${name} PRIVATE BUSRIDE_CONFIG_DIR="${BUSRIDE_CONFIG_DIR}"
    BUSRIDE_BINARY_DIR="${CMAKE_BINARY_DIR}" BUSRIDE_REFERENCE_DIR="${BUSRIDE_REFERENCE_DIR}")
endforeach()
