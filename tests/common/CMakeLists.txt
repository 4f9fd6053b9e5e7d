# Common code: linear systems, the DDS transport, the lockstep runtime, the run description, the
# component host (seat batches).
foreach(dir linear stage dds runtime scenario component cpu)
  add_subdirectory(${dir})
endforeach()
