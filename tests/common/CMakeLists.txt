# Common code: linear systems, the DDS transport, the lockstep runtime, the run description.
foreach(dir linear dds runtime scenario)
  add_subdirectory(${dir})
endforeach()
