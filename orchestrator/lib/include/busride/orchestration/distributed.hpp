#pragma once
// The chain as separate processes on DDS (DESIGN §1–3): what a run consists of, how its
// scenario travels in the ScenarioAssignment, and the orchestrator that runs it.
#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "busride/dds/topics.hpp"
#include "busride/dds/transport.hpp"
#include "busride/orchestration/scenario.hpp"
#include "busride/orchestration/timeseries.hpp"
#include "busride/runtime/lockstep.hpp"

namespace busride::orchestration {

// A scenario plus how the distributed run is laid out.
struct distributed_setup {
  scenario s;
  int grant_window = 1;
  bool timeseries = false;  // the orchestrator also collects floor + body series
  std::map<std::string, std::string> sensor_csv;  // seat → recorded floor acceleration CSV
  std::string sensor_column;                      // CSV column to replay (empty: per-seat default)
};

// Exact text form (doubles as %.17g, times as int64 ns, the road as text-format protobuf).
std::string to_config_text(const distributed_setup& d);
// Throws common::input_error naming `where` and the line/field on malformed text.
distributed_setup from_config_text(const std::string& text, const std::string& where);
// Throws common::input_error for a layout the runtime cannot run (e.g. a sensor seat in two-way).
void validate(const distributed_setup& d);

// One process of a run: id is also its DDS participant name.
struct component_spec {
  std::string id;    // "road", "vehicle", "occupant", "evaluator", "sensor-<seat>"
  std::string kind;  // "road", "vehicle", "occupant", "evaluator", "sensor"
  std::string seat;  // sensors only
};
std::vector<component_spec> components_of(const distributed_setup& d);

// Remote readers each writer must match before the run starts.
int expected_wheel_readers(const distributed_setup& d);  // vehicle
int expected_floor_readers(const distributed_setup& d);  // occupant (+ orchestrator series)
int expected_body_readers(const distributed_setup& d);   // evaluator (+ orchestrator series)
int expected_floor_writers(const distributed_setup& d);  // vehicle + one per sensor seat

// Body points carried by dds::body_response: "seat", "pelvis", "chest", "head".
double& body_point(dds::body_response& r, const std::string& point);
double body_point(const dds::body_response& r, const std::string& point);
void check_body_points(const std::vector<std::string>& points, const std::string& where);

// Metrics the evaluator publishes per seat and body point, in this order.
struct metric_def {
  const char* name;
  const char* unit;
};
const std::vector<metric_def>& evaluator_metrics();
// Name of the evaluator's probe metric (path sync before the start, see runtime/lockstep.hpp).
inline constexpr const char* probe_metric_name = "probe";

// metrics.csv: seat,point,metric,value,unit (values %.17g).
void write_metrics_csv(const std::vector<dds::metric>& metrics, const std::filesystem::path& path);

struct run_options {
  distributed_setup setup;
  std::string run_id;                         // empty: "run-<pid>"
  int domain = -1;                            // < 0: dds::pick_domain_id(pid)
  std::map<std::string, dds::vendor> vendor;  // kind (or "orchestrator") → vendor
  dds::vendor default_vendor = dds::vendor::fast;
  bool connect = false;                       // wait for running components instead of spawning
  std::string executable = "/proc/self/exe";  // spawned as `<exe> component KIND ...`
  runtime::timeouts timeouts{};
};

struct run_result {
  std::string run_id;
  int domain = 0;
  std::vector<dds::metric> metrics;  // seat order × point order × evaluator_metrics() order
  std::optional<timeseries> series;
  double wall_s = 0;  // from the first grant to the last report
  common::step_index steps = 0;
};

// Runs the scenario as processes. Throws common::input_error for bad input (before anything is
// spawned) and runtime::run_failure naming the component and step when the run fails; every
// spawned process is reaped before it returns or throws.
run_result run_distributed(const run_options& options);

}  // namespace busride::orchestration
