#pragma once
// The sensor processes of a distributed run, inside the component host
// (busride/component/component_host.hpp):
//  - `busride component sensor --csv F --seat S`: a recorded floor acceleration for one seat in
//    place of the vehicle (the floor sensor stage);
//  - `busride component sensor --id sensor-KIND-SEAT`: the run's live sensor of that id
//    (common::sensor_spec): a floor sensor in place of the vehicle or a body sensor in place of
//    the occupant model, read from a file, serial line, UDP socket or standard input.
#include "busride/component/component_host.hpp"

namespace busride::sensors {

// The component body for these options. Throws common::input_error when --csv comes without
// --seat (before any participant exists), and from the body when the run has no sensor of its id.
component::component_body sensor_component(const component::component_options& options);

}  // namespace busride::sensors
