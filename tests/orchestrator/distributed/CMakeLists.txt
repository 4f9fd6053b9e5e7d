# The distributed run: two-way coupling error against the monolithic system, then the chain as
# real processes on loopback (equality with the in-process run, vendors, isolation, kills).
busride_test(test_run_coupling SOURCES test_run_coupling.cpp LIBS busride_orchestration)
busride_test(test_run_distributed DDS SOURCES test_run_distributed.cpp LIBS busride_evaluator busride_config_proto)
add_dependencies(test_run_distributed busride fmu_source4dof_archive fmu_source4dof_fails_archive)
target_compile_definitions(test_run_distributed PRIVATE
  BUSRIDE_TEST_FMU_DIR="${CMAKE_BINARY_DIR}/tests/occupant/fmu")
# Live sensors (issue 10): emulator → pty pair (socat) / UDP on loopback → `busride run --sensor`.
busride_test(test_live_sensors DDS REAL_TIME SOURCES test_live_sensors.cpp LIBS busride_evaluator_stage busride_sensors)
add_dependencies(test_live_sensors busride)
# Multi-host runs (issue 11) on hosts made of network namespaces (root only, else skipped).
busride_test(test_run_network DDS SOURCES test_run_network.cpp)
add_dependencies(test_run_network busride)
# Intruders on a run's domain and `busride run --secure` (issue 14).
busride_test(test_run_intruder DDS SOURCES test_run_intruder.cpp LIBS busride_dds)
add_dependencies(test_run_intruder busride test_dds_intruder)
target_compile_definitions(test_run_intruder PRIVATE BUSRIDE_DDS_INTRUDER="$<TARGET_FILE:test_dds_intruder>")
# The chain on a lossy loopback (issue 14): 5 % loss, 1 ms ± 0.5 ms delay, reordering,
# duplication, in a network namespace of its own (root and nftables only, else skipped).
busride_test(test_run_lossy DDS SOURCES test_run_lossy.cpp)
add_dependencies(test_run_lossy busride)
# Co-located stages (`busride run --colocate`, issue 25) against separate processes.
busride_test(test_run_colocate DDS SOURCES test_run_colocate.cpp)
add_dependencies(test_run_colocate busride)
# A real-time loop a rig can close (issue 25): summary figures, input age, the closed loop.
busride_test(test_realtime_run DDS REAL_TIME SOURCES test_realtime_run.cpp LIBS nlohmann_json::nlohmann_json busride_common)
add_dependencies(test_realtime_run busride)
# Warm component pools (issue 32): A, B, A on one pool, the default study through the pool,
# a pooled component killed mid-sweep.
busride_test(test_component_pool DDS SOURCES test_component_pool.cpp LIBS busride_orchestration)
add_dependencies(test_component_pool busride)
