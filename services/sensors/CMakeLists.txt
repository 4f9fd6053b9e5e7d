# busride_sensors: replaying recorded sensor signals and reading live device streams (file,
# serial, UDP, stdin), the device sinks and the device emulator (no DDS inside). The replay
# process itself is `busride component sensor` (component/src/sensor_component.cpp), a thin
# adapter on this.
add_library(busride_sensors STATIC src/floor_replay.cpp src/sensor_source.cpp src/csv_line.cpp
  src/posix_fd.cpp src/sample_stream.cpp src/device_sink.cpp src/device_emulator.cpp
  src/step_resampler.cpp src/live_input.cpp src/sensor_channels.cpp src/sample_history.cpp src/source_clock.cpp)
target_include_directories(busride_sensors PUBLIC include)
target_link_libraries(busride_sensors PUBLIC busride_common busride_evaluator Threads::Threads)
busride_warnings(busride_sensors)

busride_service_parts(sensors
  STAGE stage/src/floor_sensor_stage.cpp STAGE_LINKS PUBLIC busride_sensors busride_scenario PRIVATE fmt::fmt
  COMPONENT component/src/sensor_component.cpp component/src/output_component.cpp
  COMPONENT_LINKS PRIVATE busride_config_proto spdlog::spdlog fmt::fmt)
