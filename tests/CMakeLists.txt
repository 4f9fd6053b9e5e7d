find_package(GTest REQUIRED)
include(GoogleTest)

# busride_test(name [DDS] [REAL_TIME] SOURCES... LIBS...): one GoogleTest executable registered
# with CTest. DDS: its tests start DDS processes; they share the resource lock "dds" so that two
# of them never run at once (under `ctest -j` a loaded machine could otherwise starve a 1 s
# lease). REAL_TIME: its results depend on when samples arrive (live sensors paced by the wall
# clock): each test takes both of the machine's slots, so nothing else loads the cores meanwhile.
function(busride_test name)
  cmake_parse_arguments(T "DDS;REAL_TIME" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  busride_warnings(${name})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  # tests/support: helpers shared by test folders (header-only).
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    BUSRIDE_CONFIG_DIR="${BUSRIDE_CONFIG_DIR}"
    BUSRIDE_TEST_DATA_DIR="${BUSRIDE_TEST_DATA_DIR}"
    BUSRIDE_SOURCE_DIR="${BUSRIDE_SOURCE_DIR}"
    BUSRIDE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set(props "")
  if(T_LABELS)
    list(APPEND props LABELS "${T_LABELS}")
  endif()
  if(T_DDS)
    list(APPEND props RESOURCE_LOCK dds)
  endif()
  if(T_REAL_TIME)
    list(APPEND props PROCESSORS 2)
  endif()
  if(props)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

foreach(dir common road vehicle occupant evaluator sensors orchestrator fmu cli deploy fuzz scripts)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(BUSRIDE_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()
