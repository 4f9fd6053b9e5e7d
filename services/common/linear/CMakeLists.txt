# Linear second-order systems: state space, FRF, modal analysis, exact and CVODE steppers.
add_library(busride_linear STATIC
  src/linear_system.cpp
  src/exact_stepper.cpp
  src/end_stop_stepper.cpp
  src/cvode_stepper.cpp)
target_include_directories(busride_linear PUBLIC include)
target_link_libraries(busride_linear
  PUBLIC Eigen3::Eigen busride_common
  PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixdense)
busride_warnings(busride_linear)
