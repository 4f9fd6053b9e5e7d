busride_test(evaluator_tests
  SOURCES test_weighting.cpp test_metrics.cpp test_spectral_statistics.cpp test_acceleration_csv.cpp
          test_evaluator_stage.cpp test_comparison.cpp test_regression.cpp test_filters.cpp
          test_workplace_limits.cpp test_shock.cpp
  LIBS busride_evaluator busride_evaluator_stage
  LABELS evaluator)
# Runs the built `busride` binary: make sure it is built first.
busride_test(evaluator_cli_tests
  SOURCES test_cli_evaluate.cpp
  LIBS busride_evaluator
  LABELS evaluator cli)
add_dependencies(evaluator_cli_tests busride)
