# The run description: the ScenarioAssignment text form, components and endpoint counts.
busride_test(test_run_setup SOURCES test_run_setup.cpp LIBS busride_scenario)
