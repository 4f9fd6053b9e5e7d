// busride run: the chain as separate DDS processes in lockstep (the orchestrator).
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <thread>

#include "busride/common/error.hpp"
#include "busride/distributed/distributed.hpp"
#include "busride/distributed/run_monitor.hpp"
#include "busride/farm/results.hpp"
#include "busride/farm/sweep.hpp"
#include "busride/sensors/sensor_source.hpp"
#include "cli/command.hpp"
#include "cli/component_bodies.hpp"
#include "cli/scenario_options.hpp"

namespace busride::cli {
namespace {

struct run_cli {
  scenario_cli_options scenario;
  std::string vendor = "fast";
  std::map<std::string, std::string> vendor_override;  // kind → vendor text
  int window = 1;
  std::string floor_csv, floor_seat, floor_column;
  int domain = -1;
  bool connect = false;
  bool secure = false;
  bool pin_cpus = false;
  std::vector<std::string> colocate;
  std::string colocate_in = "process";
  std::string network = "loopback";
  bool timeseries = false;
  std::string out;
  std::string run_id;
  std::vector<std::string> sensors;
  std::vector<std::string> outputs;
  std::vector<std::string> realtime;  // [FACTOR]
  std::string deadline = "soft";
  double tolerance_ms = 1.0;
  std::string late_input = "wait";
  double input_timeout_s = 5.0;
  std::int64_t max_garbled = -1;
  double input_margin_ms = 2.0;
  int rt_priority = 0;
  int cpu_latency_us = 0;  // with --realtime
  double spin_us = 0;
  bool side_by_side = false;
  std::vector<std::string> body_channels, body_tilts;
  std::string monitor;
  double monitor_linger_s = 0;
};

// KIND:TARGET=SOURCE
common::sensor_spec parse_sensor_option(const std::string& text, const std::string& column) {
  const std::string option = "--sensor " + text;
  const auto colon = text.find(':'), eq = text.find('=');
  if (colon == std::string::npos || eq == std::string::npos || eq < colon)
    throw common::input_error(option,
                              "expected KIND:TARGET=SOURCE, e.g. floor:row3=udp:127.0.0.1:9000");
  common::sensor_spec l;
  l.kind = text.substr(0, colon);
  l.target = text.substr(colon + 1, eq - colon - 1);
  l.source = text.substr(eq + 1);
  if (l.kind != "floor" && l.kind != "body" && l.kind != "road")
    throw common::input_error(option, "KIND must be road, floor or body, got '" + l.kind + "'");
  auto uri = sensors::parse_sensor_source(l.source, option);
  if (uri.kind == sensors::device_kind::file)  // the component may run in another directory
    l.source = "file:" + std::filesystem::absolute(uri.path).string();
  if (l.kind == "floor") l.column = column;
  return l;
}

runner setup(CLI::App& app) {
  auto c = std::make_shared<run_cli>();
  add_scenario_options(app, c->scenario);
  app.add_option("--dds", c->vendor, "DDS vendor of every process: fast | cyclone")
      ->capture_default_str();
  for (const char* kind : {"road", "vehicle", "occupant", "evaluator", "sensor", "orchestrator"})
    app.add_option(std::string("--dds-") + kind, c->vendor_override[kind],
                   std::string("DDS vendor of the ") + kind + " process (default: --dds)");
  app.add_option("--grant-window", c->window,
                 "steps granted ahead: 1 = strict lockstep; more lets one-way chains pipeline")
      ->capture_default_str();
  app.add_option("--floor-from-csv", c->floor_csv,
                 "replay this recorded floor acceleration at --floor-seat instead of the vehicle");
  app.add_option("--floor-seat", c->floor_seat, "seat whose floor comes from --floor-from-csv");
  app.add_option("--floor-column", c->floor_column,
                 "CSV column to replay (default <seat>.floor.acc_z or the only vertical channel)");
  app.add_option("--domain", c->domain,
                 "DDS domain id (0-101, 215-232; default: picked from the process id)");
  app.add_option("--run-id", c->run_id, "run id (default: run-<pid>)");
  app.add_flag("--pin-cpus", c->pin_cpus,
               "pin the orchestrator, road, evaluator and sinks to one CPU and the vehicle, "
               "occupant and sensors to another (faster strict lockstep with "
               "BUSRIDE_STEP_THREAD=own, either way with the default; not for a host running "
               "other work)");
  app.add_option("--colocate", c->colocate,
                 "run these stages as one process (KIND,KIND,…; repeatable; kinds: road, vehicle, "
                 "occupant, evaluator): they hand each other their values directly and still "
                 "publish their topics for sinks, sensors and the time series");
  app.add_option("--colocate-in", c->colocate_in,
                 "where the --colocate stages run: process (a host process of their own) or "
                 "orchestrator (a thread of this process: grants and reports by the DDS vendor's "
                 "intra-process delivery, no socket between them; a crashing stage ends the "
                 "run's process too)")
      ->check(CLI::IsMember({"process", "orchestrator"}))
      ->capture_default_str();
  app.add_flag("--secure", c->secure,
               "DDS Security: authentication (PKI-DH), access control (signed governance and "
               "permissions) and encryption (AES-GCM) with a CA and certificates made for this "
               "run and removed after it; one vendor for every process");
  app.add_flag("--connect", c->connect,
               "do not spawn components: wait for already running `busride component` processes");
  app.add_option("--network", c->network,
                 "DDS network profile: loopback (default), NAME (configs/networks/NAME.textproto) "
                 "or FILE; components spawned here get it too")
      ->capture_default_str();
  app.add_flag("--timeseries", c->timeseries,
               "also collect floor motion and body responses into timeseries.csv");
  app.add_option("--out", c->out, "output directory (metrics.csv, timeseries.csv, summary.json)")
      ->required();
  app.add_option(
      "--sensor", c->sensors,
      "KIND:TARGET=SOURCE: a live sensor in place of a component; KIND road (TARGET both, "
      "left or right: the measured tracks), floor (for the vehicle) or body (for the "
      "occupant model) at seat TARGET; SOURCE file:PATH, "
      "serial:DEVICE[@BAUD], udp:HOST:PORT or stdin (repeatable)");
  auto* realtime = app.add_option("--realtime", c->realtime,
                                  "pace the run on the wall clock, FACTOR times real time "
                                  "(default 1)")
                       ->expected(0, 1);
  app.add_option("--deadline", c->deadline,
                 "soft: count overruns and go on; hard: stop at the first step later than its "
                 "deadline + tolerance")
      ->check(CLI::IsMember({"soft", "hard"}))
      ->capture_default_str();
  app.add_option("--deadline-tolerance-ms", c->tolerance_ms,
                 "how late a step may complete before it is an overrun")
      ->capture_default_str();
  app.add_option(
         "--late-input", c->late_input,
         "a live input missing at its step: wait (and count), hold the last sample, or fail")
      ->check(CLI::IsMember({"wait", "hold", "fail"}))
      ->capture_default_str();
  app.add_option("--input-timeout-s", c->input_timeout_s,
                 "a live source silent this long (or without a first sample) ends the run")
      ->capture_default_str();
  app.add_option("--output-to", c->outputs,
                 "TOPIC:SEAT=SINK: write one seat's floor (FloorMotion) or body (BodyResponse), or "
                 "road:both (the profile under the leading contacts), to a device at the step "
                 "rate; SINK file:PATH, serial:DEVICE[@BAUD], udp:HOST:PORT or "
                 "stdout (repeatable)");
  app.add_option("--body-channel", c->body_channels,
                 "POINT=COLUMN: the column a body sensor reads for an occupant point, e.g. "
                 "head=CB3_40_Z (repeatable)");
  app.add_option("--body-tilt-deg", c->body_tilts,
                 "POINT=DEG: tilt of that point's accelerometer from the vertical; readings are "
                 "divided by cos(DEG) (repeatable)");
  app.add_flag("--side-by-side", c->side_by_side,
               "body sensors run beside the occupant model instead of in its place: metrics.csv "
               "also rates the measurement (measured_*) and compares the two (mae, mse, rmse, "
               "mape, r)");
  app.add_option("--max-garbled", c->max_garbled,
                 "more garbled lines than this from one source end the run (default: no limit)");
  app.add_option("--input-margin-ms", c->input_margin_ms,
                 "live sources: step k is granted when each source's sample k has arrived (on "
                 "its own clock, drift followed) plus this margin")
      ->capture_default_str();
  app.add_option("--rt-priority", c->rt_priority,
                 "run every process's stepping and DDS threads under SCHED_FIFO at this priority "
                 "(1-99) with its memory locked (needs CAP_SYS_NICE and CAP_IPC_LOCK or root)");
  app.add_option("--cpu-latency-us", c->cpu_latency_us,
                 "with --realtime: every process of the run asks the kernel for CPU wake-ups "
                 "within this many microseconds while it runs (/dev/cpu_dma_latency, as "
                 "cyclictest does; 0: idle CPUs poll instead of halting; needs root); -1: leave "
                 "the machine's idle states alone")
      ->capture_default_str();
  app.add_option("--spin-us", c->spin_us,
                 "with --realtime: busy-wait the last S microseconds before each grant instead "
                 "of sleeping (takes a core)");
  app.add_option("--monitor", c->monitor,
                 "[ADDRESS:]PORT: serve a live page of the run there (address default "
                 "127.0.0.1; PORT 0: any free port, logged): floor and body plots, running "
                 "a_w and VDV, latency, sensors, the final metrics; GET /api/state as JSON");
  app.add_option("--monitor-linger-s", c->monitor_linger_s,
                 "with --monitor: keep serving this long after the run ends")
      ->capture_default_str();
  return [c, realtime] {
    orchestration::run_options o;
    o.setup.s = scenario_from_cli(c->scenario);
    o.setup.grant_window = c->window;
    o.setup.timeseries = c->timeseries;
    for (const auto& g : c->colocate)
      o.setup.colocate.push_back(common::colocation_group(g, "--colocate " + g));
    o.colocate_in_orchestrator = c->colocate_in == "orchestrator";
    o.component_body = component_body_of;
    if (c->floor_csv.empty() != c->floor_seat.empty())
      throw common::input_error("--floor-from-csv/--floor-seat", "give both or neither");
    if (!c->floor_csv.empty()) {
      o.setup.sensor_csv[c->floor_seat] = std::filesystem::absolute(c->floor_csv).string();
      o.setup.sensor_column = c->floor_column;
    }
    for (const auto& text : c->sensors) {
      o.setup.sensors.push_back(parse_sensor_option(text, c->floor_column));
      auto& l = o.setup.sensors.back();
      l.beside_model = c->side_by_side && l.kind == "body";
      if (l.kind != "body") continue;
      for (const auto& pair : c->body_channels) {
        const auto eq = pair.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == pair.size())
          throw common::input_error("--body-channel " + pair, "expected POINT=COLUMN");
        l.channels[pair.substr(0, eq)] = pair.substr(eq + 1);
      }
      for (const auto& pair : c->body_tilts) {
        const auto eq = pair.find('=');
        std::size_t used = 0;
        double deg = 0;
        try {
          deg = std::stod(pair.substr(eq == std::string::npos ? 0 : eq + 1), &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (eq == std::string::npos || eq == 0 || used == 0 || eq + 1 + used != pair.size())
          throw common::input_error("--body-tilt-deg " + pair, "expected POINT=DEGREES");
        l.tilt_deg[pair.substr(0, eq)] = deg;
      }
    }
    for (const auto& text : c->outputs) {
      const std::string option = "--output-to " + text;
      const auto colon = text.find(':'), eq = text.find('=');
      if (colon == std::string::npos || eq == std::string::npos || eq < colon)
        throw common::input_error(option,
                                  "expected TOPIC:SEAT=SINK, e.g. floor:row3=udp:127.0.0.1:9100");
      common::output_spec out{text.substr(0, colon), text.substr(colon + 1, eq - colon - 1),
                              text.substr(eq + 1)};
      const auto uri = sensors::parse_device_sink(out.sink, option);
      if (uri.kind == sensors::device_kind::file)
        out.sink = "file:" + std::filesystem::absolute(uri.path).string();
      o.setup.outputs.push_back(std::move(out));
    }
    auto& rt = o.setup.realtime;
    if (realtime->count() > 0) {
      rt.factor = 1.0;
      if (!c->realtime.empty()) {
        std::size_t used = 0;
        try {
          rt.factor = std::stod(c->realtime.front(), &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != c->realtime.front().size() || !(rt.factor > 0) || !std::isfinite(rt.factor))
          throw common::input_error(
              "--realtime", "FACTOR must be a positive number, got '" + c->realtime.front() + "'");
      }
    }
    if (rt.factor > 0 && rt.factor != 1.0 && !o.setup.sensors.empty())
      throw common::input_error("--realtime " + c->realtime.front(),
                                "a run with live sensors (--sensor) goes at the sources' own "
                                "pace: FACTOR must be 1");
    rt.hard = c->deadline == "hard";
    if (!(c->tolerance_ms >= 0) || !std::isfinite(c->tolerance_ms))
      throw common::input_error("--deadline-tolerance-ms", "must be a non-negative number");
    rt.tolerance_ns = static_cast<common::time_ns>(c->tolerance_ms * 1e6 + 0.5);
    rt.late = common::parse_late_input(c->late_input);
    if (!(c->input_timeout_s > 0) || !std::isfinite(c->input_timeout_s) ||
        c->input_timeout_s > 86400)
      throw common::input_error("--input-timeout-s",
                                "must be a positive number of seconds (at most 86400)");
    rt.input_timeout_ns = common::seconds_to_ns(c->input_timeout_s);
    rt.max_garbled = c->max_garbled;
    if (!(c->input_margin_ms >= 0) || !std::isfinite(c->input_margin_ms) ||
        c->input_margin_ms > 10000)
      throw common::input_error("--input-margin-ms", "must be 0 to 10000 milliseconds");
    rt.input_margin_ns = static_cast<common::time_ns>(c->input_margin_ms * 1e6 + 0.5);
    if (c->rt_priority < 0 || c->rt_priority > 99)
      throw common::input_error(
          "--rt-priority", "must be 1 to 99 (SCHED_FIFO), got " + std::to_string(c->rt_priority));
    rt.rt_priority = c->rt_priority;
    if (c->cpu_latency_us < -1 || c->cpu_latency_us > 10'000'000)
      throw common::input_error("--cpu-latency-us",
                                "must be -1 (none) or 0 to 10000000 microseconds, got " +
                                    std::to_string(c->cpu_latency_us));
    rt.cpu_latency_us = rt.factor > 0 ? c->cpu_latency_us : -1;
    if (!(c->spin_us >= 0) || !std::isfinite(c->spin_us) || c->spin_us > 1e6)
      throw common::input_error("--spin-us", "must be 0 to 1000000 microseconds");
    rt.spin_ns = static_cast<common::time_ns>(c->spin_us * 1e3 + 0.5);
    if (c->max_garbled < -1) throw common::input_error("--max-garbled", "must be 0 or more");
    o.default_vendor = dds::parse_vendor(c->vendor);
    for (const auto& [kind, text] : c->vendor_override)
      if (!text.empty()) o.vendor[kind] = dds::parse_vendor(text);
    o.domain = c->domain;
    o.connect = c->connect;
    o.secure = c->secure;
    o.pin_cpus = c->pin_cpus;
    o.network = c->network;
    o.run_id = c->run_id;
    monitor::check_linger(c->monitor, c->monitor_linger_s);
    // The monitor's socket is bound first: a port in use or an address that is not on this
    // machine ends the run before any process is spawned. Its default address is loopback, so
    // with --secure nothing of the run is readable off this machine unless an address is given.
    std::optional<monitor::server> live;
    std::optional<orchestration::run_monitor_feed> feed;
    if (!c->monitor.empty()) {
      live.emplace(monitor::parse_endpoint(c->monitor, "--monitor"), monitor::run_page(),
                   "--monitor");
      feed.emplace(*live);
      live->start();
      spdlog::info("monitor: {}", live->url());
      o.monitor = &*feed;
    }
    auto linger = [&] {
      if (!live || c->monitor_linger_s <= 0) return;
      spdlog::info("monitor: serving {} for {} s more (--monitor-linger-s)", live->url(),
                   c->monitor_linger_s);
      std::this_thread::sleep_for(std::chrono::duration<double>(c->monitor_linger_s));
    };
    std::filesystem::create_directories(c->out);
    const std::filesystem::path dir(c->out);
    std::optional<orchestration::csv_sink> series;
    if (c->timeseries) o.series = &series.emplace(dir / "timeseries.csv");
    config::RunSummary summary;
    o.summary = &summary;
    orchestration::run_result r;
    try {
      r = orchestration::run_distributed(o);
    } catch (const std::exception& e) {
      // What the run did before it failed is kept: summary.json says how far it got and why,
      // and timeseries.csv.partial holds the rows already streamed.
      if (summary.status() == "failed")
        orchestration::write_summary_json(summary, dir / "summary.json");
      if (feed) {
        feed->failed(e.what(), summary);
        linger();
      }
      throw;
    }
    orchestration::write_metrics_csv(r.metrics, dir / "metrics.csv");
    orchestration::write_stepping_file(dir, r.first_grant, r.stepping_s);
    summary.set_metrics_csv((dir / "metrics.csv").string());
    orchestration::write_summary_json(summary, dir / "summary.json");
    if (feed) feed->complete(r.metrics, summary);  // after metrics.csv: the page shows that file
    spdlog::info("run {} (domain {}): {} steps in {:.3f} s ({:.1f} us/step), {} metrics in {}",
                 r.run_id, r.domain, r.steps, r.wall_s,
                 r.steps > 0 ? 1e6 * r.wall_s / static_cast<double>(r.steps) : 0.0,
                 r.metrics.size(), (dir / "metrics.csv").string());
    spdlog::info(
        "to the last step's completion {:.3f} s, {:.1f} us per step; then {:.3f} s of rating",
        r.stepping_s, r.steps > 0 ? 1e6 * r.stepping_s / static_cast<double>(r.steps) : 0.0,
        r.wall_s - r.stepping_s);
    spdlog::info(
        "grant-to-completion latency over {} grants: p50 {:.0f} us, p99 {:.0f} us, max "
        "{:.0f} us",
        r.grants, r.latency_p50_us, r.latency_p99_us, r.latency_max_us);
    if (o.setup.realtime.factor > 0)
      spdlog::info("real time x{}: {} overruns (tolerance {} ms), worst lateness {:.3f} ms",
                   o.setup.realtime.factor, r.overruns, c->tolerance_ms, summary.max_lateness_ms());
    if (o.setup.realtime.factor > 0 && summary.overrun_bursts_size() > 0) {
      // The longest burst (then the latest of those): what a rig sees as one stall.
      const config::OverrunBurst* worst = nullptr;
      for (const auto& b : summary.overrun_bursts())
        if (!worst || b.steps() > worst->steps() ||
            (b.steps() == worst->steps() && b.worst_lateness_ms() > worst->worst_lateness_ms()))
          worst = &b;
      spdlog::info(
          "worst overrun burst: {} steps from step {}, worst lateness {:.3f} ms ({} bursts; "
          "1 s windows at x{:.3f} to x{:.3f} real time)",
          worst->steps(), worst->first_step(), worst->worst_lateness_ms(),
          summary.overrun_bursts_size(), summary.realtime_factor_window_min(),
          summary.realtime_factor_window_max());
    }
    for (const auto& s : summary.sensors())
      spdlog::info(
          "{}: {} lines ({} garbled, {} dropped) at {:.1f} Hz, {} late, {} held, input age "
          "p50 {:.0f} us p99 {:.0f} us max {:.0f} us, drift {:.1f} ppm",
          s.component(), s.lines_received(), s.lines_garbled(), s.lines_dropped(),
          s.measured_rate_hz(), s.late_steps(), s.held_steps(), s.input_age().p50_us(),
          s.input_age().p99_us(), s.input_age().max_us(), s.drift_ppm());
    if (live)
      spdlog::info("monitor: {} frames, {} dropped by slow clients", live->frames_published(),
                   live->dropped_frames());
    linger();
    return exit_ok;
  };
}

const registration reg{"run", "run one scenario as separate DDS processes in lockstep", setup,
                       "busride run --seats row3 --duration-s 1 --out run1"};

}  // namespace
}  // namespace busride::cli
