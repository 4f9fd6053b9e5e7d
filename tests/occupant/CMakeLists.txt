busride_test(test_occupant
  SOURCES test_occupant_model.cpp test_occupant_dynamics.cpp
  LIBS busride_occupant)
