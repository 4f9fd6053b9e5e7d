# Benchmarks print figures (and ratios to a baseline measured in the same run); they never
# pass or fail on wall time. Each bench_<name>.cpp is one Google Benchmark executable, linked
# with the orchestration library (and through it every service it uses). Run them with scripts/bench.sh.
find_package(benchmark REQUIRED)
file(GLOB BUSRIDE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${BUSRIDE_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  busride_warnings(${name})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
  target_link_libraries(${name} PRIVATE busride_orchestration busride_dds busride_evaluator)
  target_link_libraries(${name} PRIVATE benchmark::benchmark Threads::Threads nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE BUSRIDE_CONFIG_DIR="${BUSRIDE_CONFIG_DIR}"
    BUSRIDE_BINARY_DIR="${CMAKE_BINARY_DIR}")
endforeach()
