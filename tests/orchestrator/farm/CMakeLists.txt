# Studies, sweeps (shard/merge/resume/interrupt) and results.
foreach(name study results sweep)
  busride_test(test_orchestrator_${name} DDS SOURCES test_${name}.cpp test_util.cpp
    LIBS busride_orchestration)
  # Some tests drive the `busride` executable (interrupt, DDS, merge command).
  add_dependencies(test_orchestrator_${name} busride)
  target_compile_definitions(test_orchestrator_${name} PRIVATE
    BUSRIDE_BAD_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/bad_configs")
endforeach()
