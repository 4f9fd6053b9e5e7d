# Runtime tests: the DDS transport (test_dds_*) and the lockstep runtime.
# test_dds_peer is a helper process (an echoing participant), not a test itself.
if(TARGET busride_dds)
  add_executable(test_dds_peer test_dds_peer.cpp)
  busride_warnings(test_dds_peer)
  target_link_libraries(test_dds_peer PRIVATE busride_dds)

  busride_test(test_dds_transport DDS SOURCES test_dds_transport.cpp LIBS busride_dds)
  target_compile_definitions(test_dds_transport PRIVATE BUSRIDE_DDS_PEER="$<TARGET_FILE:test_dds_peer>")
  add_dependencies(test_dds_transport test_dds_peer)
endif()
if(TARGET busride_dds)
  busride_test(test_dds_network DDS SOURCES test_dds_network.cpp LIBS busride_dds)
  target_compile_definitions(test_dds_network PRIVATE BUSRIDE_DDS_PEER="$<TARGET_FILE:test_dds_peer>")
  add_dependencies(test_dds_network test_dds_peer)
endif()

# The lockstep runtime: logic without processes, then the chain as real processes on loopback.
if(TARGET busride_runtime AND TARGET busride_orchestration)
  busride_test(test_runtime_logic SOURCES test_runtime_logic.cpp
               LIBS busride_runtime busride_orchestration busride_sensors busride_evaluator)
  busride_test(test_run_coupling SOURCES test_run_coupling.cpp LIBS busride_orchestration)
  busride_test(test_run_distributed DDS SOURCES test_run_distributed.cpp LIBS busride_evaluator)
  add_dependencies(test_run_distributed busride)
endif()
