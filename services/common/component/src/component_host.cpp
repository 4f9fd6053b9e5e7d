// `busride component KIND`: one process of a distributed run, whatever its kind.
#include "busride/component/component_host.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <set>
#include <vector>

#include "busride/common/cpu_affinity.hpp"
#include "busride/common/error.hpp"
#include "busride/runtime/realtime.hpp"

namespace busride::component {

namespace {
runtime::pacing pacing_of_one(const std::string& kind) {
  runtime::pacing p;
  // The vehicle reads grants too: the road may lead them (set_lead), the vehicle may not.
  p.reads_grants = kind == "road" || kind == "sensor" || kind == "vehicle";
  p.leads = kind == "road";  // a simulated road leads the grant (road_component.cpp)
  if (kind == "occupant") {
    p.slack = 0;
  } else if (kind == "evaluator" || kind == "sink") {
    p.slack = 64;  // off the critical path of a strict step; bounded, so queues stay finite
    p.report_every = 16;
  } else {
    p.slack = -1;  // road, vehicle, sensor: the occupant cannot be ahead of them
    p.report_every = 64;
  }
  return p;
}
}  // namespace

runtime::pacing pacing_of(const std::string& kind) {
  const auto kinds = common::kinds_of(kind);
  if (kinds.size() == 1) return pacing_of_one(kind);
  // Co-located stages step together: the process reads grants if a stage of it does, never
  // leads (a stage that follows its inputs may not run ahead), and reports as its last stage
  // that bounds the grant would (the occupant: every step; a group that ends upstream of the
  // occupant: never holds the grant back).
  runtime::pacing p;
  p.reads_grants = false;
  p.slack = -1;
  p.report_every = 64;
  for (const auto& k : kinds) {
    const auto one = pacing_of_one(k);
    p.reads_grants = p.reads_grants || one.reads_grants;
    if (one.slack >= 0) p.slack = p.slack < 0 ? one.slack : std::min(p.slack, one.slack);
    p.report_every = std::min(p.report_every, one.report_every);
  }
  return p;
}

common::step_index steps_per_sample(const common::distributed_setup& d) {
  return d.realtime.factor > 0 ? 1 : 16;
}

std::string component_id(const component_options& o) {
  if (!o.id.empty()) return o.id;
  return o.kind == "sensor" ? "sensor-" + o.seat : o.kind;
}

std::string pool_run_id(const std::string& pool, std::uint64_t n) {
  return pool + "." + std::to_string(n);
}

namespace {

// A pooled process: one participant for every run of the pool. Each run gets its own lockstep
// runtime and stage on the participant every other process of the pool has long discovered, and
// takes back the readers and writers of the run before (a run's samples carry its id, so nothing
// of an earlier run is filed into the next); one on the endpoints and matches its last run left
// starts warm (runtime::endpoint_marks). It ends when the pool's orchestrator is gone (its lease or
// its end), or after a failed run: a pool restarts its processes rather than trust a state a
// failure left behind.
void host_pooled(const component_options& o, const component_body& body) {
  const std::string id = component_id(o);
  if (o.cpu >= 0) common::pin_to_cpu(o.cpu, "--cpu");
  auto p = dds::make_participant(o.vendor, o.domain, runtime::participant_name(id, o.pool));
  p->keep_endpoints();  // each run takes back the readers and writers of the one before
  std::optional<runtime::endpoint_marks> last_run;
  auto assignments = p->create_reader<dds::scenario_assignment>(dds::topic::scenario_assignment,
                                                                dds::qos_kind::state);
  runtime::sender_guard guard(*p, o.pool);  // the pool's orchestrator: one participant
  const std::string prefix = o.pool + ".";
  const std::string orchestrator = runtime::participant_name(runtime::orchestrator_id, o.pool);
  std::set<std::string> done;
  std::vector<dds::scenario_assignment> batch;
  std::vector<std::string> senders;
  bool orchestrator_seen = false;
  auto idle_since = std::chrono::steady_clock::now();
  for (;;) {
    std::optional<dds::scenario_assignment> next;
    batch.clear();
    senders.clear();
    assignments.take(batch, &senders);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (!batch[i].run.starts_with(prefix) || done.count(batch[i].run)) continue;
      guard.check("the pool's assignments", senders[i], dds::topic::scenario_assignment);
      next = std::move(batch[i]);
    }
    if (!next) {
      for (const auto& e : p->take_peer_events()) {
        if (e.name != orchestrator) continue;
        if (e.kind == dds::peer_event_kind::discovered) orchestrator_seen = true;
        if (e.kind == dds::peer_event_kind::lost) {
          spdlog::info("{}: the orchestrator of pool {} is gone: exiting", id, o.pool);
          return;
        }
      }
      if (!orchestrator_seen && std::chrono::steady_clock::now() - idle_since > o.timeouts.start)
        throw runtime::run_failure(id + ": no orchestrator of pool '" + o.pool + "' within " +
                                   std::to_string(o.timeouts.start.count() / 1000.0) + " s");
      p->wait_for_data(std::chrono::milliseconds(200));
      continue;
    }
    done.insert(next->run);
    runtime::component_runtime rt(*p, id, o.kind, next->run, o.timeouts, pacing_of(o.kind));
    rt.set_participant_group(o.pool);
    if (last_run) rt.set_last_run(*last_run);
    try {
      const auto d = common::decode_run_setup(next->config_text,
                                              "scenario assignment of run '" + next->run + "'");
      spdlog::debug("{}: pooled run {} on domain {}, {} steps", id, next->run, o.domain,
                    d.s.steps());
      body(*p, rt, d);
      last_run = runtime::marks_of(*p);
    } catch (const std::exception& e) {
      rt.fail(e.what());
      throw;
    }
    idle_since = std::chrono::steady_clock::now();
  }
}

}  // namespace

void host_component(const component_options& o, const component_body& body) {
  if (!o.pool.empty()) return host_pooled(o, body);
  if (o.run.empty()) throw common::input_error("--run", "a run id is required");
  const std::string id = component_id(o);
  if (o.cpu >= 0) common::pin_to_cpu(o.cpu, "--cpu");  // before the participant's threads exist
  auto p = dds::make_participant(o.vendor, o.domain, runtime::participant_name(id, o.run));
  runtime::component_runtime rt(*p, id, o.kind, o.run, o.timeouts, pacing_of(o.kind));
  // The orchestrator's grants reach a component in its process inside the orchestrator's write
  // (the vendor's intra-process delivery): stepping in there would nest the orchestrator's
  // receipt of the report inside its own grant.
  if (o.in_orchestrator) rt.set_steps_on_own_thread();
  try {
    const auto a = rt.wait_assignment();
    const auto d =
        common::decode_run_setup(a.config_text, "scenario assignment of run '" + o.run + "'");
    spdlog::debug("{}: run {} on domain {} ({}), {} steps", id, o.run, o.domain,
                  dds::to_string(o.vendor), d.s.steps());
    // Held while the component runs, on whichever host it runs (the orchestrator names a refusal).
    const runtime::cpu_latency_request latency(d.realtime.cpu_latency_us);
    if (!latency.refusal().empty())
      spdlog::debug("{}: --cpu-latency-us {}: {}", id, d.realtime.cpu_latency_us,
                    latency.refusal());
    runtime::enter_realtime(d.realtime.rt_priority, id);  // issue 25: its threads on SCHED_FIFO
    body(*p, rt, d);
  } catch (const std::exception& e) {
    rt.fail(e.what());
    throw;
  }
}

}  // namespace busride::component
