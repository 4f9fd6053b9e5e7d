#pragma once
// The orchestrator of the chain as separate processes on DDS (docs/time-and-lockstep.md,
// docs/dds.md): spawns or connects to the components of a run (common/run_setup.hpp says which),
// grants steps and collects the metrics and time series.
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "busride/chain/timeseries.hpp"
#include "busride/component/component_host.hpp"
#include "busride/dds/topics.hpp"
#include "busride/dds/transport.hpp"
#include "busride/runtime/lockstep.hpp"
#include "busride/scenario/run_setup.hpp"
#include "run_summary.pb.h"

namespace busride::orchestration {

using common::distributed_setup;
class run_monitor_feed;  // run_monitor.hpp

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
  // Network profile (dds::load_network: "loopback", NAME or FILE) of the orchestrator and of the
  // components it spawns. A Fast DDS Discovery Server of the profile on this host is started here.
  std::string network = "loopback";
  // DDS Security (dds/security.hpp): a CA, certificates, governance and permissions made for this
  // run in a private temporary folder (removed afterwards) that only the spawned components are
  // told about. Same-vendor runs only; not with `connect` (hand-started components have no way
  // to the run's credentials).
  bool secure = false;
  // Pins the orchestrator and the components it spawns to two CPUs (common/cpu_affinity.hpp):
  // the compute chain on one, the rest on the other. Ignored, with a warning, on one CPU.
  bool pin_cpus = false;
  // With setup.timeseries: where the floor and body rows go, step by step as they complete
  // (memory does not grow with the duration). end() is called after the last step.
  timeseries_sink* series = nullptr;
  // `--monitor`: the live view, fed with the floor and body rows (the orchestrator reads them as
  // for the time series) and the grant latency on the orchestrator's thread, never waiting.
  run_monitor_feed* monitor = nullptr;
  // Filled as the run goes, also when it fails (status, error, what was done): summary.json.
  config::RunSummary* summary = nullptr;
  // Where co-located stages (setup.colocate) run: false, a host process of their own, spawned as
  // any component is; true, a thread of this process on a participant of its own, so that grants
  // and reports pass between it and the orchestrator by the vendor's intra-process delivery with
  // no socket in between (ROS 2's component container). A stage that crashes then takes the
  // orchestrator with it. Not with `connect` or `secure`. Needs component_body.
  bool colocate_in_orchestrator = false;
  // What a component of given options runs (cli/component_bodies.hpp): the body of a component
  // started in this process.
  std::function<component::component_body(const component::component_options&)> component_body;
};

struct run_result {
  std::string run_id;
  int domain = 0;
  std::vector<dds::metric> metrics;  // seat × point × evaluator::body_point_metrics() order
  double wall_s = 0;                 // from the first grant to the last report
  // From the first grant to the last step's completion by the end of the chain: wall_s without
  // the sinks' end of run (the evaluator's rating and metrics).
  double stepping_s = 0;
  std::chrono::steady_clock::time_point first_grant{};  // when stepping began
  common::step_index steps = 0;
  // Grant-to-completion latency (one sample per grant: every step in strict lockstep).
  double latency_p50_us = 0, latency_p99_us = 0, latency_max_us = 0;
  std::uint64_t grants = 0;
  std::int64_t overruns = 0;  // real time only
  // A pooled run (pool.hpp): readers and writers the orchestrator made for it (0 once its pool
  // made them all), and whether it and every component started warm (runtime::endpoint_marks).
  std::uint64_t endpoints_created = 0;
  bool warm_start = false;
};

// Runs the scenario as processes. Throws common::input_error for bad input (before anything is
// spawned) and runtime::run_failure naming the component and step when the run fails; every
// spawned process is reaped before it returns or throws.
run_result run_distributed(const run_options& options);

}  // namespace busride::orchestration
