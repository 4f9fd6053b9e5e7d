# busride_component_host: the process host every component body runs in (participant, lockstep
# runtime, scenario assignment), the stage host that runs any stage on the DDS topics, and the seat
# batches of the floor, force and body topics. No physics.
add_library(busride_component_host STATIC src/component_host.cpp src/seat_samples.cpp
            src/stage_host.cpp)
target_include_directories(busride_component_host PUBLIC include)
target_link_libraries(busride_component_host PUBLIC busride_scenario busride_runtime busride_dds busride_stage
                      PRIVATE spdlog::spdlog fmt::fmt)
busride_warnings(busride_component_host)
