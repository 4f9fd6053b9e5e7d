# The distributed run: two-way coupling error against the monolithic system, then the chain as
# real processes on loopback (equality with the in-process run, vendors, isolation, kills).
busride_test(test_run_coupling SOURCES test_run_coupling.cpp LIBS busride_orchestration)
busride_test(test_run_distributed DDS SOURCES test_run_distributed.cpp LIBS busride_evaluator)
add_dependencies(test_run_distributed busride)
