# Where the processes of a run execute: the CPU placement of --pin-cpus.
busride_test(test_cpu_affinity SOURCES test_cpu_affinity.cpp LIBS busride_common)
