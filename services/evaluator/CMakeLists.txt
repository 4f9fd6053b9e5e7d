# ISO 2631-1 evaluation maths: frequency weightings, r.m.s./VDV/MTVV metrics, spectra, statistics
# and the acceleration CSV reader. No DDS inside: the evaluator process and the CLI call it.
add_library(busride_evaluator STATIC
  src/weighting.cpp
  src/metrics.cpp
  src/spectral.cpp
  src/statistics.cpp
  src/acceleration_csv.cpp
  src/comparison.cpp
  src/regression.cpp
  src/filters.cpp
  src/workplace_limits.cpp
  src/shock.cpp)
target_include_directories(busride_evaluator PUBLIC include)
target_link_libraries(busride_evaluator PUBLIC busride_common PRIVATE busride_linear Eigen3::Eigen)
busride_warnings(busride_evaluator)

# The evaluator names the body points as the occupant model does: the orchestrator ships them.
busride_service_parts(evaluator
  STAGE stage/src/evaluator_stage.cpp STAGE_LINKS PUBLIC busride_evaluator busride_stage busride_scenario PRIVATE spdlog::spdlog fmt::fmt
  COMPONENT component/src/evaluator_component.cpp)
