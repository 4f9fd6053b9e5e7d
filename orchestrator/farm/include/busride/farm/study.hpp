#pragma once
// A study (configs/studies/*.textproto, config::Study): sweeps that expand into a grid of
// scenarios, plus explicit scenarios. Loading validates everything a run would reject later,
// so a bad file fails at once with file:line:column and the field.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "busride/scenario/scenario.hpp"
#include "scenario.pb.h"

namespace busride::orchestration {

using common::coupling;
using common::parse_coupling;
using common::scenario;

// One cell of a study, in expansion order (sweeps in file order, road × speed, then explicit).
struct study_scenario {
  scenario spec;                    // what runs (spec.id is unique in the study)
  std::string sweep;                // sweep name, or "scenarios" for an explicit one
  std::string road;                 // road name
  std::vector<std::string> points;  // body points reported (occupant point names)
  std::map<std::string, std::string> point_labels;  // model point → the study's name for it
  bool keep_timeseries = false;     // time series kept for the report
  bool seat_map = false;            // the sweep asked for a seat map
};

struct study {
  std::string name;
  std::string description;
  std::string source;  // file it came from
  config::Study config;
  std::vector<study_scenario> scenarios;

  const study_scenario* find(const std::string& id) const;
};

// Loads and validates a study file (text format, or JSON when it ends in .json). Throws
// common::input_error naming file:line:column and the field.
study load_study(const std::filesystem::path& path);

// Validates and expands `config`; `where` names the source, `text` (may be empty) is the
// text-format source used to point errors at a line.
study study_from_config(const config::Study& config, const std::string& where,
                        const std::string& text);

// The default study shipped with busride (configs/studies/default.textproto).
std::filesystem::path default_study_path();


}  // namespace busride::orchestration
