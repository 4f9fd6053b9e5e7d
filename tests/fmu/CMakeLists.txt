# The exported FMUs (issue 26) under a master of the tests' own (dlopen + the FMI 2.0 C API).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TEST_FMU_LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(TEST_FMU_TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
busride_test(test_fmu_export SOURCES test_fmu_export.cpp test_fmu_reimport.cpp
  LIBS busride_fmu_export PkgConfig::TEST_FMU_LIBZIP PkgConfig::TEST_FMU_TINYXML2 ${CMAKE_DL_LIBS})
target_include_directories(test_fmu_export PRIVATE ${BUSRIDE_SOURCE_DIR}/services/occupant/include)
# The README's example master, built as written and run by the test on the exported chain FMU.
add_executable(fmu_example_master ${BUSRIDE_SOURCE_DIR}/docs/examples/fmu_master.c)
target_include_directories(fmu_example_master PRIVATE
  ${BUSRIDE_SOURCE_DIR}/orchestrator/fmu/include ${BUSRIDE_SOURCE_DIR}/services/occupant/include)
target_link_libraries(fmu_example_master PRIVATE ${CMAKE_DL_LIBS})
target_compile_options(fmu_example_master PRIVATE -Wall -Wextra)
add_dependencies(test_fmu_export fmu_example_master)
target_compile_definitions(test_fmu_export PRIVATE
  BUSRIDE_FMU_EXAMPLE_MASTER="$<TARGET_FILE:fmu_example_master>")
add_dependencies(test_fmu_export busride)
# The FMU's model alone (no orchestration: also in scripts/sanitize.sh).
busride_test(test_fmu_slave SOURCES test_fmu_slave.cpp LIBS busride_fmu_slave)
