#pragma once
// A scenario as its protobuf message (config::Scenario), field for field: the one conversion the
// run setup (run_setup.cpp) and the scenario text of `busride run --scenario` share.
#include "busride/scenario/scenario.hpp"
#include "scenario.pb.h"

namespace busride::common {

config::Scenario to_config(const scenario& s);
// Every field as the message holds it (its zero when absent): no defaults, no validation.
scenario scenario_fields(const config::Scenario& c);

}  // namespace busride::common
