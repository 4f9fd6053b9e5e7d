# The in-process chain against the analytic frequency response of vehicle + occupant.
busride_test(test_chain SOURCES test_chain.cpp LIBS busride_orchestration)
