# Orchestration, grouped as orchestrator/ is: the in-process chain, the distributed run, the
# farm (studies, sweeps, results) and the report.
foreach(dir chain distributed farm report)
  add_subdirectory(${dir})
endforeach()
