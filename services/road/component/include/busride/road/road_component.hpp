#pragma once
// The road process of a distributed run (`busride component road`): the road stage as the
// component host runs it (busride/component/stage_host.hpp).
#include "busride/component/stage_host.hpp"

namespace busride::road {

// The road stage of the assigned run and how its wheel input travels. Throws
// common::input_error for a bad road configuration.
component::stage_process road_process(const common::distributed_setup& d);

}  // namespace busride::road
