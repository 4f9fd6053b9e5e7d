# Sensor readers: the floor replay library and the floor sensor stage.
busride_test(test_sensors SOURCES test_floor_replay.cpp
  LIBS busride_sensors_stage busride_sensors busride_evaluator)
