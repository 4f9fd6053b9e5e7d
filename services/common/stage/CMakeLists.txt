# The stage interface every component implements (setup, initialize, do_step over int64-ns
# time; declared input and output ports) and the in-process runner of stages in step order.
# No DDS and no physics.
add_library(busride_stage STATIC src/stage.cpp src/stage_chain.cpp)
target_include_directories(busride_stage PUBLIC include)
target_link_libraries(busride_stage PUBLIC busride_common)
busride_warnings(busride_stage)
