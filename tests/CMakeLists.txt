find_package(GTest REQUIRED)
include(GoogleTest)

# busride_test(name SOURCES... LIBS...): one GoogleTest executable registered with CTest.
function(busride_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  busride_warnings(${name})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    BUSRIDE_CONFIG_DIR="${BUSRIDE_CONFIG_DIR}"
    BUSRIDE_REFERENCE_DIR="${BUSRIDE_REFERENCE_DIR}"
    BUSRIDE_SOURCE_DIR="${BUSRIDE_SOURCE_DIR}"
    BUSRIDE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
endfunction()

foreach(dir common road vehicle occupant evaluator sensors runtime orchestrator cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(BUSRIDE_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()
