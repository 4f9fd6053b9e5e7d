# Orchestration, grouped as orchestrator/ is: the in-process chain, the distributed run, the
# farm (studies, sweeps, results), the report and optimisation.
foreach(dir chain distributed farm report optim)
  add_subdirectory(${dir})
endforeach()
