# The lockstep runtime's logic without processes (grant policy, step-indexed inboxes).
busride_test(test_runtime_logic SOURCES test_runtime_logic.cpp test_step_latency.cpp test_realtime_stats.cpp
             test_alloc_counter.cpp test_cpu_latency.cpp
             LIBS busride_runtime)
# Steps on the DDS receive thread (issue 9): real participants of both vendors, in one process.
busride_test(test_listener_stepper DDS SOURCES test_listener_stepper.cpp LIBS busride_runtime)
