# Common code: linear systems, the DDS transport, the lockstep runtime, the run description, the
# component host (seat batches), child processes.
foreach(dir linear stage dds runtime scenario component cpu process)
  add_subdirectory(${dir})
endforeach()
