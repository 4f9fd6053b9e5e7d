#pragma once
// The vehicle process of a distributed run (`busride component vehicle`): the vehicle stage as
// the component host runs it (busride/component/stage_host.hpp).
#include "busride/component/stage_host.hpp"

namespace busride::vehicle {

// The vehicle stage of the assigned run and how its floor motion travels. Throws
// common::input_error for a bad vehicle or seat.
component::stage_process vehicle_process(const common::distributed_setup& d);

}  // namespace busride::vehicle
