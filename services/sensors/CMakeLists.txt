# busride_sensors: replaying recorded sensor signals (no DDS inside). The replay process itself is
# `busride component sensor` (orchestrator/lib/src/adapter_sensor.cpp), a thin adapter on this.
add_library(busride_sensors STATIC src/floor_replay.cpp)
target_include_directories(busride_sensors PUBLIC include)
target_link_libraries(busride_sensors PUBLIC busride_common busride_evaluator)
busride_warnings(busride_sensors)
