# Orchestration, grouped as orchestrator/ is: the in-process chain, the distributed run, the
# farm (studies, sweeps, results), the report, optimisation and the live monitor.
foreach(dir chain distributed farm report optim monitor)
  add_subdirectory(${dir})
endforeach()
