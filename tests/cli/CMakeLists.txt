busride_test(test_simulate_cli SOURCES test_simulate_cli.cpp LIBS busride_orchestration)
add_dependencies(test_simulate_cli busride)
busride_test(test_occupant_response_cli SOURCES test_occupant_response_cli.cpp
  LIBS protobuf::libprotobuf)
add_dependencies(test_occupant_response_cli busride)
busride_test(test_report_cli SOURCES test_report_cli.cpp LIBS busride_evaluator fmt::fmt)
add_dependencies(test_report_cli busride)
# The footer example of every subcommand's --help, run as written (some start DDS processes).
busride_test(test_help_cli DDS SOURCES test_help_cli.cpp)
add_dependencies(test_help_cli busride)
