#pragma once
// The floor-sensor process of a distributed run (`busride component sensor --csv F --seat S`):
// publishes a recorded floor acceleration for one seat in place of the vehicle, through the
// floor sensor stage, inside the component host (busride/component/component_host.hpp).
#include "busride/component/component_host.hpp"

namespace busride::sensors {

// The component body for these options. Throws common::input_error when --csv or --seat is
// missing (before any participant exists).
component::component_body sensor_component(const component::component_options& options);

}  // namespace busride::sensors
