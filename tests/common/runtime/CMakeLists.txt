# The lockstep runtime's logic without processes (grant policy, step-indexed inboxes).
busride_test(test_runtime_logic SOURCES test_runtime_logic.cpp test_step_latency.cpp
             LIBS busride_runtime)
