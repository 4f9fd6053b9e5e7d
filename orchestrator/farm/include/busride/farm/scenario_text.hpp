#pragma once
// A scenario as exact configuration text (protobuf text format of config::Scenario): what the
// orchestrator sends to component processes and what `busride run --scenario FILE` reads.
#include <string>

#include "busride/scenario/scenario.hpp"
#include "busride/scenario/scenario_config.hpp"
#include "scenario.pb.h"

namespace busride::orchestration {

using common::coupling;
using common::parse_coupling;
using common::scenario;

using common::to_config;
// `where` names the source (file) in error messages.
scenario from_config(const config::Scenario& c, const std::string& where);

std::string to_text(const scenario& s);
scenario scenario_from_text(const std::string& text, const std::string& where);
scenario load_scenario(const std::string& path);

}  // namespace busride::orchestration
