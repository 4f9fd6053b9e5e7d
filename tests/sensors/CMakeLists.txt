# Sensor readers: the floor replay library and the floor sensor stage; the device streams
# (file, serial via a pty, UDP on 127.0.0.1, pipes) and `busride emulate-device`.
busride_test(test_sensors SOURCES test_floor_replay.cpp test_device_streams.cpp test_step_grid.cpp
  test_source_clock.cpp
  LIBS busride_sensors_stage busride_sensors busride_evaluator util)
add_dependencies(test_sensors busride)
