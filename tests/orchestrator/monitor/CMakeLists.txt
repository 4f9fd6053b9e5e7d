# The live monitor (issue 29): its server alone, then `busride run --monitor` and `busride sweep
# --monitor` read in headless Chromium over the DevTools protocol.
busride_test(test_monitor_server SOURCES test_monitor_server.cpp LIBS busride_monitor)
busride_test(test_run_monitor DDS REAL_TIME SOURCES test_run_monitor.cpp
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_run_monitor busride)
target_include_directories(test_run_monitor PRIVATE ../distributed)
busride_test(test_sweep_monitor SOURCES test_sweep_monitor.cpp
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_sweep_monitor busride)
target_include_directories(test_sweep_monitor PRIVATE ../distributed)
