# ISO 2631-1 evaluation maths: frequency weightings, r.m.s./VDV/MTVV metrics, spectra, statistics
# and the acceleration CSV reader. No DDS inside: the evaluator process and the CLI call it.
add_library(busride_evaluator STATIC
  src/weighting.cpp
  src/metrics.cpp
  src/spectral.cpp
  src/statistics.cpp
  src/acceleration_csv.cpp)
target_include_directories(busride_evaluator PUBLIC include)
target_link_libraries(busride_evaluator PUBLIC busride_common PRIVATE Eigen3::Eigen)
busride_warnings(busride_evaluator)

# The stage (stage/): the step function that `busride simulate` and the process both call.
add_library(busride_evaluator_stage STATIC stage/src/evaluator_stage.cpp)
target_include_directories(busride_evaluator_stage PUBLIC stage/include)
target_link_libraries(busride_evaluator_stage PUBLIC busride_evaluator)
busride_warnings(busride_evaluator_stage)

# The process adapter (component/): `busride component evaluator`, the stage on DDS.
add_library(busride_evaluator_component STATIC component/src/evaluator_component.cpp)
target_include_directories(busride_evaluator_component PUBLIC component/include)
target_link_libraries(busride_evaluator_component PUBLIC busride_evaluator_stage busride_component_host PRIVATE busride_occupant)
busride_warnings(busride_evaluator_component)
