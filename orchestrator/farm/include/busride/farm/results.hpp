#pragma once
// Results of a sweep: per-scenario metrics files (what `busride run` and the in-process
// executor write), the tidy results.csv of a whole study and its JSON summary.
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "busride/evaluator/evaluator_stage.hpp"
#include "busride/farm/study.hpp"
#include "busride/chain/timeseries.hpp"
#include "scenario.pb.h"

#include <google/protobuf/message.h>

namespace busride::orchestration {

// One line of a scenario's metrics.csv (what the evaluator stage produces).
using evaluator::metric_row;

// seat,point,metric,value,unit with round-trip precision.
void write_metrics_csv(const std::vector<metric_row>& rows, const std::filesystem::path& path);
// Throws common::input_error naming file:line for a malformed file.
std::vector<metric_row> read_metrics_csv(const std::filesystem::path& path);

// Reads a CSV written by write_csv (header time_s,<names...>).
timeseries read_timeseries_csv(const std::filesystem::path& path);

// Layout of a sweep's output folder.
struct results_layout {
  std::filesystem::path root;
  std::filesystem::path scenarios() const { return root / "scenarios"; }
  std::filesystem::path scenario(const std::string& id) const { return scenarios() / id; }
  std::filesystem::path study_file() const { return root / "study.textproto"; }
  std::filesystem::path results_csv() const { return root / "results.csv"; }
  std::filesystem::path summary_json() const { return root / "summary.json"; }
  std::filesystem::path report_html() const { return root / "report.html"; }
};

// A scenario folder is finished when it holds metrics.csv and the exact scenario text that
// produced it (a changed configuration is recomputed, never mixed up with old results).
bool scenario_finished(const results_layout& layout, const study_scenario& cell);

// Reads every finished scenario of `selection` (indices into st.scenarios; empty = all) into a
// Results message: metrics filtered to the cell's points, comfort bands from a_w.
config::Results collect_results(const study& st, const results_layout& layout,
                                const std::vector<std::size_t>& selection = {});

// Tidy table: scenario,sweep,road,speed_kmh,vehicle,occupant,seat,point,metric,value,unit.
void write_results_csv(const config::Results& results, const std::filesystem::path& path);
// Any summary message as JSON (proto field names, every field printed), written atomically.
void write_summary_json(const google::protobuf::Message& summary,
                        const std::filesystem::path& path);

// Writes `text` to `path` through a temporary file and a rename, so a reader never sees half.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace busride::orchestration
