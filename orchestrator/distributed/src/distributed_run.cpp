// The orchestrator of a distributed run: spawns (or waits for) the component processes, grants
// steps, watches its children and the peers' leases, collects metrics and time series.
#include <signal.h>
#include <unistd.h>

#include <google/protobuf/text_format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "busride/chain/chain.hpp"
#include "busride/common/cpu_affinity.hpp"
#include "busride/common/error.hpp"
#include "busride/component/component_host.hpp"
#include "busride/component/seat_samples.hpp"
#include "busride/component/stage_host.hpp"
#include "busride/dds/network.hpp"
#include "busride/dds/security.hpp"
#include "busride/distributed/distributed.hpp"
#include "busride/distributed/pool.hpp"
#include "busride/distributed/process.hpp"
#include "busride/distributed/run_monitor.hpp"
#include "busride/evaluator/evaluator_stage.hpp"
#include "busride/farm/results.hpp"
#include "busride/runtime/listener_stepper.hpp"
#include "busride/runtime/realtime.hpp"
#include "busride/sensors/floor_sensor_stage.hpp"
#include "busride/sensors/sensor_source.hpp"

namespace busride::orchestration {
namespace {

std::atomic<int> interrupted{0};
void busride_run_on_interrupt(int sig) {
  interrupted.store(sig);
}

// A component run as a thread of the orchestrator's process
// (run_options::colocate_in_orchestrator), on a participant of its own: what `busride component`
// runs in a process (component::host_component), with its steps on its own thread. It reports a
// failure to the coordinator as a process does; check() names one whose report did not get
// through.
class in_process_component {
 public:
  in_process_component(component::component_options options, component::component_body body)
      : id_(component::component_id(options)), s_(std::make_shared<state>()) {
    thread_ = std::thread([s = s_, options = std::move(options), body = std::move(body)] {
      std::string error;
      try {
        component::host_component(options, body);
      } catch (const std::exception& e) {
        error = e.what();
      } catch (...) {
        error = "an unknown exception";
      }
      {
        std::lock_guard lock(s->m);
        s->error = std::move(error);
        s->done = true;
      }
      s->cv.notify_all();
    });
  }
  in_process_component(const in_process_component&) = delete;
  in_process_component& operator=(const in_process_component&) = delete;
  // The run has ended (shut down or aborted) before this: the host ends on its own then. One that
  // does not within `linger` is left to the process's exit, named.
  ~in_process_component() {
    constexpr auto linger = std::chrono::seconds(10);
    std::unique_lock lock(s_->m);
    if (s_->cv.wait_for(lock, linger, [&] { return s_->done; })) {
      lock.unlock();
      thread_.join();
    } else {
      spdlog::error(
          "component '{}' (in the orchestrator's process) did not end within {} s "
          "after the run; left to the exit",
          id_, linger.count());
      thread_.detach();  // it owns what it uses (s_, its options and body)
    }
  }
  // Throws runtime::run_failure when the component ended with an error.
  void check() const {
    std::lock_guard lock(s_->m);
    if (s_->done && !s_->error.empty())
      throw runtime::run_failure("component '" + id_ +
                                 "' (in the orchestrator's process) failed: " + s_->error);
  }

 private:
  struct state {
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    std::string error;
  };
  std::string id_;
  std::shared_ptr<state> s_;
  std::thread thread_;
};

// SIGINT/SIGTERM while a run is on: stop it cleanly (children are killed and reaped).
class interrupt_guard {
 public:
  interrupt_guard() {
    interrupted.store(0);
    struct sigaction sa {};
    sa.sa_handler = busride_run_on_interrupt;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, &old_int_);
    ::sigaction(SIGTERM, &sa, &old_term_);
  }
  ~interrupt_guard() {
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

// The real path of this executable: children show up in `ps` as what they are
// (`.../busride component vehicle ...`), not as "exe" through /proc/self/exe.
std::string executable_path(const std::string& requested) {
  if (requested != "/proc/self/exe") return requested;
  std::error_code ec;
  const auto real = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? requested : real.string();
}

// The private folder of a secure run's credentials (mode 0700), removed with everything in it
// when the run is over, whatever way it ends.
struct secure_folder {
  std::filesystem::path path;
  secure_folder() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "busride-secure-XXXXXX").string();
    if (!::mkdtemp(tmpl.data()))
      throw std::runtime_error("--secure: cannot create a private folder in " +
                               std::filesystem::temp_directory_path().string() +
                               " for the run's credentials");
    path = tmpl;
  }
  ~secure_folder() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  secure_folder(const secure_folder&) = delete;
  secure_folder& operator=(const secure_folder&) = delete;
};

// A secure run is refused up front where it could not work: hand-started components (they
// cannot have the run's credentials), one vendor's plugins missing, or two vendors (Fast DDS 2.9
// and Cyclone 0.10 do not complete each other's DDS Security handshake: measured in
// tests/common/dds/test_dds_security.cpp, the pair never matches).
template <class vendor_fn>
void refuse_insecure_setup(const run_options& o, const std::vector<common::component_spec>& comps,
                           const vendor_fn& vendor_of) {
  if (o.connect)
    throw common::input_error("--secure",
                              "cannot be combined with --connect: the run makes its "
                              "credentials (a CA of its own) for the components it "
                              "spawns, and hand-started components have none");
  const dds::vendor mine = vendor_of("orchestrator");
  for (const auto& c : comps)
    if (vendor_of(c.kind) != mine)
      throw common::input_error(
          "--secure", std::string("a secure run needs one DDS vendor for every process, and the "
                                  "orchestrator runs ") +
                          dds::to_string(mine) + " while the " + c.kind + " runs " +
                          dds::to_string(vendor_of(c.kind)) +
                          ": Fast DDS 2.9 and Cyclone DDS 0.10 do not complete each other's DDS "
                          "Security handshake. Use --dds fast or --dds cyclone for all of them");
  if (const auto why = dds::security_unavailable(mine == dds::vendor::cyclone); !why.empty())
    throw common::input_error("--secure", why);
}

// The setup as the components receive it: with the facts of the models loaded here, so that no
// component loads another service's model (run_setup.hpp).
distributed_setup with_model_facts(distributed_setup d, const chain_models& m) {
  for (const auto& t : m.vehicle.contacts()) d.contacts.push_back({t.name, t.x_m, t.y_m});
  d.body_points = m.occupant->point_names();
  d.coupled_mass_kg = coupled_mass_kg(d.s, m);
  if (const auto travel = m.occupant->seat_travel()) d.seat_travel_limit_m = travel->limit_m;
  return d;
}

// The recorded floors and the live sources, read or parsed before anything is spawned.
void check_sensor_inputs(const distributed_setup& d) {
  for (const auto& [seat, csv] : d.sensor_csv) {
    const sensors::floor_sensor_stage sensor(d.s, seat, csv, d.sensor_column);
    if (const auto note = sensor.note(); !note.empty()) spdlog::warn("{}", note);
  }
  for (const auto& l : d.sensors) sensors::parse_sensor_source(l.source, l.option());
}

// A run across hosts: the network profile in force, and its Fast DDS Discovery Server when
// this host is the profile's server (none on loopback).
template <class vendor_fn>
std::unique_ptr<dds::discovery_server> start_network(
    const run_options& o, const dds::network_profile& net,
    const std::vector<common::component_spec>& comps, const vendor_fn& vendor_of,
    const run_result& result) {
  std::unique_ptr<dds::discovery_server> server;
  if (!net.is_loopback()) {
    if (net.discovery_server) {
      // Fast DDS client/server discovery never meets a Cyclone participant.
      std::vector<std::string> kinds{"orchestrator"};
      if (!o.connect)
        for (const auto& c : comps) kinds.push_back(c.kind);
      for (const auto& k : kinds)
        if (vendor_of(k) != dds::vendor::fast)
          throw common::input_error(
              "--network " + o.network,
              "the profile's fast_discovery_server is Fast DDS only, and the " + k +
                  " runs Cyclone DDS: a mixed-vendor run needs a profile without it (peers)");
    }
    dds::use_network(net, result.domain);
    if (net.discovery_server && dds::this_host(net).name == net.server_host) {
      server = dds::start_discovery_server(net, result.domain);
      spdlog::info("Fast DDS Discovery Server of run {} on {}", result.run_id, server->locator());
    }
  }
  return server;
}

// --secure: the run's credentials (a CA of its own, an identity per process) in `credentials`,
// and the orchestrator's own in `own`.
template <class vendor_fn>
void make_credentials(const run_options& o, const std::vector<common::component_spec>& comps,
                      const std::vector<std::string>& ids, const vendor_fn& vendor_of,
                      const run_result& result, std::optional<secure_folder>& credentials,
                      dds::participant_options& own) {
  refuse_insecure_setup(o, comps, vendor_of);
  credentials.emplace();
  std::vector<std::string> identities{runtime::orchestrator_id};
  identities.insert(identities.end(), ids.begin(), ids.end());
  dds::write_run_credentials(credentials->path, result.domain, identities);
  own.security = dds::credentials_of(credentials->path, runtime::orchestrator_id);
  spdlog::info("run {}: DDS Security on (a CA of its own, {} identities, in {})", result.run_id,
               identities.size(), credentials->path.string());
}

// --pin-cpus: this process on the control CPU (before the participant's threads start), and
// where the components go; none when this process may use one CPU only.
std::optional<common::cpu_placement> place_cpus(const std::string& run_id) {
  std::optional<common::cpu_placement> cpus = common::place_on(common::allowed_cpus());
  if (!cpus) {
    spdlog::warn("run {}: --pin-cpus needs two CPUs, this process may use one: not pinned", run_id);
  } else {
    common::pin_to_cpu(cpus->control, "--pin-cpus");  // before the participant's threads
    spdlog::info(
        "run {}: orchestrator, road, evaluator and sinks on CPU {}; vehicle, occupant "
        "and sensors on CPU {}",
        run_id, cpus->control, cpus->chain);
  }
  return cpus;
}

void start_summary(config::RunSummary& summary, const run_result& result,
                   const distributed_setup& d, common::step_index steps) {
  summary.set_run(result.run_id);
  summary.set_scenario(d.s.id);
  summary.set_status("running");
  summary.set_steps(steps);
  summary.set_realtime_factor(d.realtime.factor);
  summary.set_deadline(d.realtime.hard ? "hard" : "soft");
  summary.set_deadline_tolerance_ms(static_cast<double>(d.realtime.tolerance_ns) / 1e6);
  summary.set_late_input(common::to_string(d.realtime.late));
  summary.set_cpu_latency_us(d.realtime.cpu_latency_us);
}

// The summary's progress so far: grants, latencies, rows written and each component's report.
void record_progress(config::RunSummary& summary, const runtime::coordinator& co,
                     const std::vector<common::component_spec>& comps,
                     common::step_index next_row) {
  summary.set_steps_granted(co.granted() + 1);
  runtime::fill_latency(*summary.mutable_step_latency(), co.latency());
  summary.set_overruns(co.overruns());
  if (const auto* rt = co.realtime_figures()) {
    if (rt->steps() > 0)
      summary.set_max_lateness_ms(static_cast<double>(co.max_lateness_ns()) / 1e6);
    runtime::fill_latency(*summary.mutable_warm_up_step_latency(), co.warm_up_latency());
    summary.clear_lateness_histogram();
    for (std::size_t i = 0; i < rt->histogram().size(); ++i) {
      auto& b = *summary.add_lateness_histogram();
      b.set_upper_us(static_cast<double>(runtime::realtime_stats::bucket_upper_us[i]));
      b.set_count(static_cast<std::uint32_t>(rt->histogram()[i]));
    }
    summary.set_warm_up_steps(static_cast<std::uint32_t>(co.warm_up_steps()));
    summary.set_realtime_factor_window_min(rt->window_factor_min());
    summary.set_realtime_factor_window_max(rt->window_factor_max());
    summary.clear_overrun_bursts();
    for (const auto& burst : rt->bursts()) {
      auto& b = *summary.add_overrun_bursts();
      b.set_first_step(static_cast<std::uint32_t>(burst.first_step));
      b.set_steps(static_cast<std::uint32_t>(burst.steps));
      b.set_worst_lateness_ms(static_cast<double>(burst.worst_lateness_ns) / 1e6);
    }
  }
  summary.set_timeseries_rows(static_cast<std::uint64_t>(next_row));
  summary.clear_components();
  for (const auto& c : comps) {
    auto& part = *summary.add_components();
    part.set_component(c.id);
    part.set_kind(c.kind);
    part.set_last_step(co.last_reported(c.id));
    std::istringstream work(co.work_report(c.id));
    double p50 = 0, p99 = 0, max = 0;
    std::uint64_t count = 0;
    if (work >> p50 >> p99 >> max >> count) {
      auto& w = *part.mutable_step_work();
      w.set_p50_us(p50);
      w.set_p99_us(p99);
      w.set_max_us(max);
      w.set_count(count);
      double peak_kib = 0;
      if (work >> peak_kib) part.set_peak_rss_mb(peak_kib / 1024.0);
      long long allocs = 0, counted = 0;
      if (work >> allocs >> counted && counted >= 0) {
        part.set_step_allocations(static_cast<std::uint64_t>(allocs));
        part.set_steps_counted(static_cast<std::uint64_t>(counted));
        long long vendor = 0;
        if (work >> vendor && vendor >= 0)
          part.set_vendor_step_allocations(static_cast<std::uint64_t>(vendor));
      }
    }
  }
}

// The command line of component `c`'s process.
template <class vendor_fn>
std::vector<std::string> component_argv(const std::string& executable,
                                        const common::component_spec& c, const run_result& result,
                                        const vendor_fn& vendor_of, const dds::network_profile& net,
                                        const std::optional<secure_folder>& credentials,
                                        const std::optional<common::cpu_placement>& cpus,
                                        const distributed_setup& d) {
  std::vector<std::string> argv{executable,
                                "component",
                                c.kind,
                                "--run",
                                result.run_id,
                                "--domain",
                                std::to_string(result.domain),
                                "--dds",
                                dds::to_string(vendor_of(c.kind)),
                                "--id",
                                c.id};
  if (!net.is_loopback())
    argv.insert(argv.end(), {"--network", std::filesystem::absolute(net.source).string()});
  if (credentials) argv.insert(argv.end(), {"--secure-dir", credentials->path.string()});
  if (cpus) {
    // Co-located stages ("road+vehicle+…") run on the chain's CPU when one of them would.
    int cpu = cpus->control;
    for (const auto& kind : common::kinds_of(c.kind))
      if (cpus->of(kind) == cpus->chain) cpu = cpus->chain;
    argv.insert(argv.end(), {"--cpu", std::to_string(cpu)});
  }
  if (c.kind == "sensor" && !common::find_sensor(d, c.id)) {  // a recorded floor CSV
    argv.insert(argv.end(), {"--csv", d.sensor_csv.at(c.seat), "--seat", c.seat});
    if (!d.sensor_column.empty()) argv.insert(argv.end(), {"--column", d.sensor_column});
  }
  return argv;
}

// The run's timing from the coordinator, once it has stepped.
void read_timing(run_result& result, const runtime::coordinator& co,
                 std::chrono::steady_clock::time_point start,
                 std::chrono::steady_clock::time_point end) {
  result.wall_s = std::chrono::duration<double>(end - start).count();
  result.stepping_s =
      std::chrono::duration<double>(co.last_step_completed().value_or(end) - start).count();
  result.latency_p50_us = co.latency().quantile_us(0.50);
  result.latency_p99_us = co.latency().quantile_us(0.99);
  result.latency_max_us = co.latency().max_us();
  result.grants = co.latency().count();
  result.overruns = co.overruns();
}

// Metrics in a fixed order whatever order they arrived in: seat, point, then metric as
// evaluator::body_point_metrics lists them.
void sort_metrics(std::vector<dds::metric>& metrics, const std::vector<std::string>& seats,
                  const std::vector<std::string>& points) {
  auto seat_index = [&](const std::string& s) {
    return std::find(seats.begin(), seats.end(), s) - seats.begin();
  };
  auto point_index = [&](const std::string& s) {
    return std::find(points.begin(), points.end(), s) - points.begin();
  };
  auto metric_index = [&](const std::string& s) {
    const auto& all = evaluator::body_point_metrics();
    return std::find_if(all.begin(), all.end(),
                        [&](const evaluator::metric_def& m) { return s == m.name; }) -
           all.begin();
  };
  std::stable_sort(metrics.begin(), metrics.end(), [&](const dds::metric& x, const dds::metric& y) {
    return std::tuple(seat_index(x.seat), point_index(x.point), metric_index(x.name)) <
           std::tuple(seat_index(y.seat), point_index(y.point), metric_index(y.name));
  });
}

// What one run needs beside its options: the orchestrator's participant, the component
// processes it watches (spawned here, or a pool's, which outlive the run), and the participant
// group of the members (a pool's; empty: the run's).
struct run_context {
  dds::participant& p;
  child_processes& children;
  std::function<void()> spawn;  // starts the run's processes; empty: they are running
  std::string group;
  bool pooled = false;  // the processes serve the next run: not waited for after the shutdown
  std::optional<runtime::endpoint_marks> last_run;  // a pool's participant after its last run
  bool cpu_latency_held = false;  // the orchestrator holds d.realtime.cpu_latency_us
  std::function<void()> watch;    // checks the components in this process (throws run_failure)
};

// One run on an orchestrator participant that exists: assign, wait for the components, grant,
// collect the metrics (and the series), shut the run down.
run_result run_on(const run_options& o, const distributed_setup& d, const chain_models& models,
                  const std::vector<common::component_spec>& comps, run_result result,
                  run_context& ctx) {
  auto& p = ctx.p;
  const auto points = models.occupant->point_names();
  std::optional<timeseries_tee> tee;
  timeseries_sink* series = o.series;
  if (o.monitor)
    series = o.series ? &tee.emplace(std::vector<timeseries_sink*>{o.series, o.monitor})
                      : static_cast<timeseries_sink*>(o.monitor);
  const auto steps = d.s.steps();
  std::vector<std::string> ids;
  for (const auto& c : comps) ids.push_back(c.id);
  runtime::coordinator co(p, result.run_id, ids, runtime::grant_policy(d.grant_window, steps),
                          o.timeouts);
  if (!ctx.group.empty()) co.set_participant_group(ctx.group);
  if (ctx.last_run) co.set_last_run(*ctx.last_run);
  const auto created_before = p.endpoints_created();
  for (const auto& c : comps) co.set_pacing(c.id, component::pacing_of(c.kind));
  if (d.realtime.factor > 0) {
    runtime::realtime_pacing pace;
    pace.factor = d.realtime.factor;
    pace.step_ns = d.s.step_ns;
    pace.hard = d.realtime.hard;
    pace.tolerance_ns = d.realtime.tolerance_ns;
    // Live sources pace the run on their own clocks (issue 25); recorded floors do not.
    for (const auto& l : d.sensors) pace.clocked_by.push_back(l.id());
    pace.margin_ns = d.realtime.input_margin_ns;
    pace.spin_ns = d.realtime.spin_ns;
    co.set_realtime(pace);
  }
  common::step_index next_row = 0;  // the next time-series row to write
  config::RunSummary scratch_summary;
  config::RunSummary& summary = o.summary ? *o.summary : scratch_summary;
  start_summary(summary, result, d, steps);
  summary.set_cpu_latency_held(ctx.cpu_latency_held);
  auto fill_progress = [&] { record_progress(summary, co, comps, next_row); };
  auto metric_reader = p.create_reader<dds::metric>(dds::topic::metric, dds::qos_kind::control);
  std::vector<dds::metric> metrics;
  std::optional<runtime::subscription<dds::floor_motion, component::seat_floor>> floors;
  std::optional<runtime::subscription<dds::body_response, component::seat_body>> bodies;
  if (d.timeseries) {
    floors.emplace(p, dds::topic::floor_motion, result.run_id,
                   [](dds::floor_motion& f, auto& in) { component::file_seats(f, in); });
    bodies.emplace(p, dds::topic::body_response, result.run_id, component::body_filer(points));
  }
  // The series streams out row by row once a step's floor and body samples of every seat are
  // in; the inboxes keep only what is not written yet.
  bool streaming = false;
  std::vector<double> row;
  std::vector<vehicle::mount_motion> fl(d.s.seats.size());
  std::vector<occupant::body_response> bo(d.s.seats.size());
  auto stream_rows = [&] {
    for (; next_row <= steps; ++next_row) {
      for (const auto& seat : d.s.seats)
        if (!floors->inbox().has(seat, next_row) || !bodies->inbox().has(seat, next_row)) return;
      for (std::size_t i = 0; i < d.s.seats.size(); ++i) {
        const auto& f = floors->inbox().at(d.s.seats[i], next_row);
        const auto& b = bodies->inbox().at(d.s.seats[i], next_row);
        fl[i] = {f.z_m, f.z_dot_mps, f.z_ddot_mps2, f.x_ddot_mps2, f.y_ddot_mps2};
        bo[i].acc_mps2 = b.acc_mps2;
        bo[i].seat_force_n = b.seat_force_n;
      }
      fill_row(row, fl, bo);
      series->row(common::step_time(next_row, d.s.step_ns), row);
      floors->inbox().release_before(next_row + 1);
      bodies->inbox().release_before(next_row + 1);
    }
  };
  std::vector<dds::metric> batch;
  std::vector<std::string> metric_senders;
  runtime::sender_guard metric_guard(p, result.run_id);  // the metrics: one evaluator
  bool metric_synced = false;
  co.add_drain([&] {
    batch.clear();
    metric_senders.clear();
    metric_reader.take(batch, &metric_senders);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      auto& m = batch[i];
      if (m.run != result.run_id) continue;
      metric_guard.check("the metrics", metric_senders[i], dds::topic::metric);
      if (m.name == component::probe_metric_name)
        metric_synced = true;
      else
        metrics.push_back(std::move(m));
    }
    if (floors) floors->drain();
    if (bodies) bodies->drain();
    if (streaming) stream_rows();
  });

  if (o.monitor) co.add_drain([&] { o.monitor->tick(co); });

  dds::scenario_assignment a;
  a.run = result.run_id;
  a.scenario = d.s.id;
  a.config_text = common::encode_run_setup(with_model_facts(d, models));
  a.step_ns = d.s.step_ns;
  a.steps = steps;
  co.assign(a);

  co.set_watchdog([&] {
    if (const int sig = interrupted.load())
      throw runtime::run_failure(std::string("interrupted by signal ") + ::strsignal(sig));
    for (const auto& e : ctx.children.poll())
      throw runtime::run_failure("component " + co.where(e.name) + " " + e.describe());
    if (ctx.watch) ctx.watch();
  });
  try {
    if (ctx.spawn) ctx.spawn();
    if (o.connect)
      spdlog::info("run {} on domain {}: waiting for components {}", result.run_id, result.domain,
                   fmt::format("{}", fmt::join(ids, ", ")));
    co.wait_ready([&] {
      if (!metric_synced || metric_reader.matched() < 1) return false;
      if (!floors) return true;
      for (const auto& seat : d.s.seats)
        if (!floors->inbox().has(seat, runtime::probe_step) ||
            !bodies->inbox().has(seat, runtime::probe_step))
          return false;
      return floors->matched() >= common::expected_floor_writers(d) &&
             bodies->matched() >= common::expected_body_writers(d);
    });
    if (d.timeseries) {
      series->begin(signal_names(d.s, points));
      streaming = true;
    }
    spdlog::info("run {} on domain {}: {} components ready, granting {} steps (window {})",
                 result.run_id, result.domain, ids.size(), steps, d.grant_window);
    const auto start = std::chrono::steady_clock::now();
    result.first_grant = start;
    co.run();
    const auto end = std::chrono::steady_clock::now();
    read_timing(result, co, start, end);
    if (o.monitor) o.monitor->stepped(co);
    summary.set_wall_s(result.wall_s);
    fill_progress();
    for (const auto& l : d.sensors) {
      auto* part = summary.add_sensors();
      if (!google::protobuf::TextFormat::ParseFromString(co.finish_message(l.id()), part))
        spdlog::warn("{}: its summary could not be read", l.id());
    }

    const auto& count_text = co.finish_message(common::process_of(d, "evaluator"));
    const std::size_t expected = count_text.empty() ? 0 : std::stoul(count_text);
    co.wait([&] { return metrics.size() >= expected; }, "the evaluator's metrics");
    sort_metrics(metrics, d.s.seats, points);
    result.metrics = std::move(metrics);

    if (d.timeseries) {
      co.wait(
          [&] {
            stream_rows();
            return next_row > steps;
          },
          "the floor and body time series");
      series->end();
    }
    co.shutdown(!ctx.pooled);
    result.endpoints_created = p.endpoints_created() - created_before;
    result.warm_start = co.warm_start();
    if (!ctx.pooled) {
      for (const auto& e : ctx.children.wait_all(std::chrono::seconds(5)))
        if (!e.clean()) spdlog::warn("component '{}' {} after the run", e.name, e.describe());
      ctx.children.terminate_all();
    }
    summary.set_status("complete");
  } catch (const std::exception& e) {
    fill_progress();
    summary.set_status("failed");
    summary.set_error(e.what());
    co.abort();
    ctx.children.terminate_all();  // a pool starts its processes afresh after a failed run
    throw;
  }
  return result;
}

}  // namespace

void write_metrics_csv(const std::vector<dds::metric>& metrics, const std::filesystem::path& path) {
  // The one metrics.csv writer (results.hpp), so `run` and the sweep write the same file.
  std::vector<metric_row> rows;
  rows.reserve(metrics.size());
  for (const auto& m : metrics) rows.push_back({m.seat, m.point, m.name, m.value, m.unit});
  write_metrics_csv(rows, path);
}

run_result run_distributed(const run_options& o) {
  distributed_setup d = o.setup;
  validate(d);
  if (o.colocate_in_orchestrator) {
    const char* option = "--colocate-in orchestrator";
    if (d.colocate.empty())
      throw common::input_error(option, "has nothing to host: give --colocate KIND,KIND,...");
    if (o.connect)
      throw common::input_error(option,
                                "cannot be combined with --connect (the orchestrator "
                                "starts the co-located stages itself)");
    if (o.secure)
      throw common::input_error(option,
                                "cannot be combined with --secure (each participant of a "
                                "secure run presents credentials of its own process)");
    if (!o.component_body)
      throw std::invalid_argument("run_distributed: colocate_in_orchestrator without a body");
  }
  // The monitor plots and rates the floor and body rows: the orchestrator reads them as it does
  // for the time series (and the writers wait for it as a reader of theirs).
  if (o.monitor) d.timeseries = true;
  // Input errors surface here, before anything is spawned.
  runtime::steps_on_receive_thread();  // a bad BUSRIDE_STEP_THREAD (the components read it too)
  const auto models = load_chain_models(d.s);
  const auto points = models.occupant->point_names();
  const auto steps = d.s.steps();
  check_sensor_inputs(d);
  const std::string executable = executable_path(o.executable);
  const dds::network_profile net = dds::load_network(o.network);
  if (o.setup.timeseries && !o.series)
    throw std::invalid_argument("run_distributed: a time series was asked for without a sink");

  run_result result;
  result.steps = steps;
  result.run_id = o.run_id.empty() ? "run-" + std::to_string(::getpid()) : o.run_id;
  result.domain = o.domain < 0 ? dds::pick_domain_id(static_cast<std::uint64_t>(::getpid()))
                               : dds::validate_domain_id(o.domain, "--domain");
  if (o.monitor) o.monitor->attach(d, result.run_id);
  auto vendor_of_kind = [&](const std::string& kind) {
    const auto it = o.vendor.find(kind);
    return it == o.vendor.end() ? o.default_vendor : it->second;
  };
  // Co-located stages share one participant: they must share a vendor.
  for (const auto& g : d.colocate)
    for (const auto& kind : common::kinds_of(g))
      if (vendor_of_kind(kind) != vendor_of_kind(common::kinds_of(g).front()))
        throw common::input_error(
            "--colocate " + g, "its stages share one participant, but the " +
                                   common::kinds_of(g).front() + " runs " +
                                   dds::to_string(vendor_of_kind(common::kinds_of(g).front())) +
                                   " and the " + kind + " " + dds::to_string(vendor_of_kind(kind)));
  auto vendor_of = [&](const std::string& kind) {
    return vendor_of_kind(common::kinds_of(kind).front());
  };

  const auto comps = components_of(d);
  std::vector<std::string> ids;
  for (const auto& c : comps) ids.push_back(c.id);
  const auto server = start_network(o, net, comps, vendor_of, result);
  std::optional<secure_folder> credentials;
  dds::participant_options own;
  if (o.secure) make_credentials(o, comps, ids, vendor_of, result, credentials, own);
  std::optional<common::cpu_placement> cpus;
  if (o.pin_cpus) cpus = place_cpus(result.run_id);
  // For the whole run, as each component holds its own (component_host.cpp).
  runtime::cpu_latency_request latency(d.realtime.cpu_latency_us);
  if (!latency.refusal().empty())
    spdlog::warn(
        "--cpu-latency-us {}: {}: idle CPUs may sleep deeply and wake late (run as root "
        "to hold it, or pass --cpu-latency-us -1 not to ask)",
        d.realtime.cpu_latency_us, latency.refusal());
  // Before the participant: its threads start on SCHED_FIFO too.
  runtime::enter_realtime(d.realtime.rt_priority, "orchestrator");
  auto p = dds::make_participant(vendor_of("orchestrator"), result.domain,
                                 runtime::participant_name(runtime::orchestrator_id, result.run_id),
                                 own);
  child_processes children;
  // After the participant: stopped (each waits for its thread) before it.
  std::vector<std::unique_ptr<in_process_component>> in_process;
  run_context ctx{*p, children, {}, {}, false, std::nullopt, latency.held(), {}};
  if (!o.connect)
    ctx.spawn = [&] {
      for (const auto& c : comps) {
        if (o.colocate_in_orchestrator && common::kinds_of(c.kind).size() > 1) {
          component::component_options co;
          co.kind = c.kind;
          co.id = c.id;
          co.run = result.run_id;
          co.domain = result.domain;
          co.vendor = vendor_of(c.kind);
          co.in_orchestrator = true;
          spdlog::info("component {} runs in this process (--colocate-in orchestrator)", c.id);
          in_process.push_back(std::make_unique<in_process_component>(co, o.component_body(co)));
          continue;
        }
        children.spawn(c.id,
                       component_argv(executable, c, result, vendor_of, net, credentials, cpus, d));
      }
    };
  ctx.watch = [&] {
    for (const auto& m : in_process) m->check();
  };
  interrupt_guard guard;
  return run_on(o, d, models, comps, result, ctx);  // a copy: the spawn above reads `result`
}

}  // namespace busride::orchestration

namespace busride::orchestration {

component_pool::component_pool(pool_options options) : o_(std::move(options)) {
  dds::validate_domain_id(o_.domain, "pool domain");
}

component_pool::~component_pool() {
  stop();
}

void component_pool::stop() {
  // The participant first, while its peers still acknowledge what it wrote: a Cyclone writer
  // deleted with samples unacknowledged lingers (1 s by default), and its processes, killed
  // first, never would.
  p_.reset();
  children_.terminate_all();
  key_.clear();
}

void component_pool::restart(const std::vector<std::vector<std::string>>& argv,
                             const std::vector<std::string>& ids, dds::vendor orchestrator) {
  stop();
  ++generation_;
  // A group per set of processes: the leases of a set it replaced run out later (about 1 s),
  // and must not read as the loss of a process of this one.
  group_ = o_.name + "-g" + std::to_string(generation_);
  p_ = dds::make_participant(orchestrator, o_.domain,
                             runtime::participant_name(runtime::orchestrator_id, group_));
  p_->keep_endpoints();  // its runs' readers and writers, made once (transport.hpp)
  last_run_.reset();
  for (std::size_t i = 0; i < argv.size(); ++i) {
    auto args = argv[i];
    const auto pool = std::find(args.begin(), args.end(), "--pool");
    *(pool + 1) = group_;
    if (o_.log_dir.empty())
      children_.spawn(ids[i], args);
    else
      children_.spawn(ids[i], args, o_.log_dir / (ids[i] + ".log"));
  }
  spdlog::info("pool {}: {} component processes on domain {}", group_, ids.size(), o_.domain);
}

run_result component_pool::run(const distributed_setup& setup, timeseries_sink* series,
                               config::RunSummary* summary) {
  distributed_setup d = setup;
  validate(d);
  if (d.realtime.factor > 0 || !d.sensors.empty() || !d.outputs.empty())
    throw common::input_error("component pool",
                              "runs scenarios as fast as they go: no real time, live sensors or "
                              "output sinks (use `busride run`)");
  runtime::steps_on_receive_thread();
  const auto models = load_chain_models(d.s);
  check_sensor_inputs(d);
  if (d.timeseries && !series)
    throw std::invalid_argument("component_pool::run: a time series was asked for without a sink");
  auto vendor_of_kind = [&](const std::string& kind) {
    const auto it = o_.vendor.find(kind);
    return it == o_.vendor.end() ? o_.default_vendor : it->second;
  };
  auto vendor_of = [&](const std::string& kind) {
    return vendor_of_kind(common::kinds_of(kind).front());
  };
  const auto comps = components_of(d);
  const dds::network_profile net = dds::load_network("loopback");
  run_result result;
  result.steps = d.s.steps();
  result.run_id = "";  // `--pool GROUP` in place of `--run ID`: restart() names the group
  result.domain = o_.domain;
  const std::optional<secure_folder> no_credentials;
  const std::optional<common::cpu_placement> no_cpus;
  std::vector<std::vector<std::string>> argv;
  std::vector<std::string> ids;
  // What the processes are: their command lines (kind, id, vendor, a recorded floor's file),
  // and the occupant model when it is an FMU (a library loaded into the occupant process).
  std::string key = dds::to_string(vendor_of("orchestrator"));
  for (const auto& c : comps) {
    auto args = component_argv(executable_path(o_.executable), c, result, vendor_of, net,
                               no_credentials, no_cpus, d);
    const auto run = std::find(args.begin(), args.end(), "--run");
    *run = "--pool";
    for (const auto& a : args) key += " " + a;
    key += "\n";
    argv.push_back(std::move(args));
    ids.push_back(c.id);
  }
  if (d.s.occupant.ends_with(".fmu")) key += "fmu " + d.s.occupant;
  const auto exited = children_.poll();
  for (const auto& e : exited)
    spdlog::warn("pool {}: component '{}' {} between runs: starting a new set", group_, e.name,
                 e.describe());
  if (key != key_ || !exited.empty() || children_.running() != comps.size()) {
    restart(argv, ids, vendor_of("orchestrator"));
    key_ = key;
  }
  run_options o;
  o.setup = d;
  o.timeouts = o_.timeouts;
  o.series = series;
  o.summary = summary;
  result.run_id = component::pool_run_id(group_, ++runs_);
  run_context ctx{*p_, children_, {}, group_, true, last_run_, false, {}};
  try {
    auto r = run_on(o, d, models, comps, result, ctx);  // a copy: the spawn above reads `result`
    last_run_ = runtime::marks_of(*p_);
    return r;
  } catch (...) {
    stop();  // the next run starts afresh
    throw;
  }
}

}  // namespace busride::orchestration
