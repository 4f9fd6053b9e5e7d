# The HTML report of a sweep (rendered in headless Chromium), on the farm's test helpers.
busride_test(test_orchestrator_report DDS SOURCES test_report.cpp ../farm/test_util.cpp
  LIBS busride_orchestration)
add_dependencies(test_orchestrator_report busride)
target_include_directories(test_orchestrator_report PRIVATE ../farm)
