# Studies, sweeps (shard/merge/resume/interrupt), results and the report.
set(_dir ${CMAKE_CURRENT_SOURCE_DIR})
foreach(name study results sweep report)
  if(EXISTS ${_dir}/test_${name}.cpp)
    busride_test(test_orchestrator_${name} DDS SOURCES test_${name}.cpp test_util.cpp
      LIBS busride_orchestration)
    # Some tests drive the `busride` executable (interrupt, DDS, merge command).
    add_dependencies(test_orchestrator_${name} busride)
    target_compile_definitions(test_orchestrator_${name} PRIVATE
      BUSRIDE_BAD_CONFIG_DIR="${_dir}/bad_configs")
  endif()
endforeach()
