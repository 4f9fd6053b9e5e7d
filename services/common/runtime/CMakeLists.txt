# busride_runtime: the lockstep runtime of docs/time-and-lockstep.md on top of the DDS transport.
# Generic: it moves grants, reports, announcements and step-indexed samples, and knows no physics.
add_library(busride_runtime STATIC src/grant_policy.cpp src/listener_stepper.cpp src/lockstep.cpp src/step_latency.cpp src/realtime_stats.cpp src/realtime.cpp src/alloc_counter.cpp)
target_include_directories(busride_runtime PUBLIC include)
target_link_libraries(busride_runtime PUBLIC busride_common busride_dds)
busride_warnings(busride_runtime)
