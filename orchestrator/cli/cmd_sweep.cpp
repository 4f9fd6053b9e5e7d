// busride sweep [FILE]: every scenario of a study, in parallel worker processes, resumable and
// shardable; writes results.csv, summary.json and report.html into --out.
#include <signal.h>
#include <unistd.h>

#include <fmt/format.h>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <thread>

#include "busride/common/error.hpp"
#include "busride/distributed/pool.hpp"
#include "busride/farm/sweep.hpp"
#include "busride/farm/sweep_monitor.hpp"
#include "cli/command.hpp"

namespace busride::cli {
namespace {
namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};
// Internal linkage: other subcommands have interrupt handlers of their own.
void on_sweep_interrupt(int) {
  g_stop.store(true);
}

struct sweep_cli {
  std::string file;
  std::string preset;  // every sweep and scenario on this vehicle (and its own seat layout)
  int workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string out = "results/sweep";
  std::string shard = "1/1";
  std::string executor;  // default: dds when `busride run` exists, else in-process
  std::string dds;
  bool secure = false;
  std::string pool = "on";
  std::vector<std::string> colocate;
  bool timeseries = false;
  int grant_window = 0;  // 0: orch::default_grant_window(dds)
  int retries = 1;
  bool no_report = false;
  std::string progress = "auto";
  std::string monitor;
  double monitor_linger_s = 0;
};

std::string format_duration(double s) {
  if (s < 0) return "--:--";
  const long t = static_cast<long>(s + 0.5);
  return t >= 3600 ? fmt::format("{}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60)
                   : fmt::format("{}:{:02}", t / 60, t % 60);
}

bool has_command(const std::string& name) {
  return std::any_of(commands().begin(), commands().end(),
                     [&](const command& c) { return c.name == name; });
}

runner setup(CLI::App& app) {
  auto o = std::make_shared<sweep_cli>();
  app.add_option("file", o->file, "study file (default: configs/studies/default.textproto)");
  app.add_option("--preset", o->preset,
                 "run every sweep and scenario of the study with this vehicle preset (name in "
                 "configs/vehicles/ or file) and its own seat layout, e.g. source-appendix");
  app.add_option("--workers,-j", o->workers, "parallel scenarios (default: number of cores)")
      ->check(CLI::Range(1, 64));
  app.add_option("--out,-o", o->out, "output folder (resumable: finished scenarios are kept)");
  app.add_option("--shard", o->shard,
                 "run only part i of N of the scenarios (i/N); see `busride merge`");
  app.add_option(
         "--executor", o->executor,
         "dds (each scenario via `busride run` as component processes in its own DDS domain) "
         "or in-process (baseline); default dds when available")
      ->check(CLI::IsMember({"dds", "in-process"}));
  app.add_option("--dds", o->dds, "DDS vendor passed to `busride run` (fast | cyclone)");
  app.add_option("--pool", o->pool,
                 "dds: on = each worker keeps one warm set of component processes and runs its "
                 "scenarios on it one after the other; off = a `busride run` with its own "
                 "processes per scenario (also what --secure takes)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_option("--colocate", o->colocate,
                 "dds: run these stages of every scenario as one process (KIND,KIND,…; "
                 "repeatable; as `busride run --colocate`); on a pool all four share one by "
                 "default, `none`: each stage in a process of its own");
  app.add_flag("--timeseries", o->timeseries, "keep the time series of every scenario");
  app.add_flag("--secure", o->secure,
               "dds: each scenario's run with DDS Security (`busride run --secure`: a CA and "
               "certificates of its own)");
  app.add_option("--grant-window", o->grant_window,
                 "dds: steps granted ahead for one-way runs (1 = strict lockstep; same results; "
                 "default 256, with --dds cyclone 16)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--retries", o->retries, "run a failed scenario again up to this many times")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
  app.add_flag("--no-report", o->no_report, "skip report.html");
  app.add_option("--progress", o->progress, "auto (bar on a terminal) | bar | lines | none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
  app.add_option("--monitor", o->monitor,
                 "[ADDRESS:]PORT: serve a live page of the sweep there (address default "
                 "127.0.0.1; PORT 0: any free port, logged): scenarios done, running and failed, "
                 "ETA, workers, the comfort table and map, each finished scenario's plots; GET "
                 "/api/state as JSON");
  app.add_option("--monitor-linger-s", o->monitor_linger_s,
                 "with --monitor: keep serving this long after the sweep ends")
      ->capture_default_str();
  return [o] {
    namespace orch = busride::orchestration;
    const fs::path file = o->file.empty() ? orch::default_study_path() : fs::path(o->file);
    auto st = orch::load_study(file);
    if (!o->preset.empty()) {
      // The study's seat layouts belong to its vehicles: the preset rides on its own layout
      // (the layout named like it), as `simulate --preset` does.
      config::Study c = st.config;
      for (auto& sw : *c.mutable_sweeps()) {
        sw.set_vehicle(o->preset);
        sw.clear_seat_layout();
      }
      for (auto& sc : *c.mutable_scenarios()) {
        sc.set_vehicle(o->preset);
        sc.clear_seat_layout();
      }
      st = orch::study_from_config(c, file.string() + " with --preset " + o->preset, "");
    }
    const auto part = orch::parse_shard(o->shard);
    std::string executor_name = o->executor;
    if (executor_name.empty()) executor_name = has_command("run") ? "dds" : "in-process";
    if (executor_name == "dds" && !has_command("run"))
      throw common::input_error("--executor", "dds needs `busride run`, which this build lacks");
    if (!o->colocate.empty() && executor_name != "dds")
      throw common::input_error("--colocate",
                                "co-locates the processes of --executor dds (the in-process "
                                "executor runs every stage in one process anyway)");
    if (o->secure && executor_name != "dds")
      throw common::input_error("--secure",
                                "DDS Security needs --executor dds (the in-process "
                                "executor runs no DDS at all)");
    monitor::check_linger(o->monitor, o->monitor_linger_s);
    // Bound before any scenario starts: a port in use or an address not on this machine ends
    // the sweep first. Loopback unless an address is given (so also with --secure).
    std::optional<monitor::server> live;
    std::optional<orch::sweep_monitor_feed> feed;
    if (!o->monitor.empty()) {
      live.emplace(monitor::parse_endpoint(o->monitor, "--monitor"), monitor::sweep_page(),
                   "--monitor");
      feed.emplace(*live, st, o->out, orch::shard_selection(st.scenarios.size(), part));
      live->start();
      std::cerr << "monitor: " << live->url() << "\n";
    }
    std::unique_ptr<orch::scenario_executor> executor;
    if (executor_name == "dds") {
      orch::dds_executor_options d;
      d.busride = fs::canonical("/proc/self/exe");
      d.vendor = o->dds;
      d.secure = o->secure;
      d.workers = o->workers;
      d.grant_window = o->grant_window > 0 ? o->grant_window : orch::default_grant_window(o->dds);
      for (const auto& g : o->colocate) {
        if (g == "none") {
          d.separate = true;
          continue;
        }
        (void)busride::common::colocation_group(g, "--colocate " + g);  // named before it starts
        d.colocate.push_back(g);
      }
      if (d.separate && !d.colocate.empty())
        throw common::input_error("--colocate", "none runs every stage apart: give no group");
      // DDS Security makes a run's credentials per run: its runs keep their own processes.
      if (o->pool == "on" && !o->secure)
        executor = orch::make_pool_executor(d);
      else
        executor = orch::make_dds_executor(d);
    } else {
      executor = orch::make_in_process_executor();
    }

    orch::sweep_options so;
    so.out = o->out;
    so.workers = o->workers;
    so.part = part;
    so.all_timeseries = o->timeseries;
    so.report = !o->no_report;
    so.stop = &g_stop;
    so.retries = o->retries;
    so.on_retry = [](const std::string& what) { std::cerr << "\nretrying " << what << "\n"; };
    std::string mode = o->progress;
    if (mode == "auto") mode = ::isatty(STDERR_FILENO) ? "bar" : "lines";
    if (feed) so.on_launch = [&feed](const orch::sweep_progress& p) { feed->launched(p); };
    so.on_progress = [mode, &feed](const orch::sweep_progress& p) {
      if (feed) feed->progress(p);
      if (mode == "none") return;
      const double frac =
          p.total ? static_cast<double>(p.done + p.failed) / static_cast<double>(p.total) : 1.0;
      if (mode == "bar") {
        const int width = 30, filled = static_cast<int>(frac * width + 0.5);
        std::cerr << fmt::format(
                         "\r[{}{}] {}/{} {:3.0f}%  running {}  failed {}  elapsed {}  ETA {}  ",
                         std::string(static_cast<std::size_t>(filled), '#'),
                         std::string(static_cast<std::size_t>(width - filled), '.'),
                         p.done + p.failed, p.total, 100 * frac, p.running, p.failed,
                         format_duration(p.elapsed_s), format_duration(p.eta_s))
                  << std::flush;
        if (p.done + p.failed == p.total) std::cerr << "\n";
      } else {
        std::cerr << fmt::format(
            "progress: {}/{} done ({:.0f}%), {} failed, elapsed {}, ETA {}{}\n", p.done + p.failed,
            p.total, 100 * frac, p.failed, format_duration(p.elapsed_s), format_duration(p.eta_s),
            p.last.empty() ? "" : ", last " + p.last);
      }
    };

    struct sigaction sa {};
    sa.sa_handler = on_sweep_interrupt;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, nullptr);
    ::sigaction(SIGTERM, &sa, nullptr);

    std::cerr << fmt::format(
        "sweep '{}': {} scenario(s){}, executor {}, {} worker(s), out {}\n", st.name,
        orch::shard_selection(st.scenarios.size(), part).size(),
        part.count > 1 ? fmt::format(" (shard {}/{})", part.index, part.count) : "",
        executor->name(), o->workers, o->out);
    const auto outcome = orch::run_sweep(st, *executor, so);
    if (feed) {
      feed->complete(outcome);
      if (o->monitor_linger_s > 0) {
        std::cerr << fmt::format("monitor: serving {} for {} s more (--monitor-linger-s)\n",
                                 live->url(), o->monitor_linger_s);
        std::this_thread::sleep_for(std::chrono::duration<double>(o->monitor_linger_s));
      }
    }
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    if (outcome.skipped)
      std::cerr << fmt::format("skipped {} scenario(s) finished by an earlier run\n",
                               outcome.skipped);
    if (outcome.interrupted) {
      std::cerr << fmt::format(
          "\ninterrupted: {} scenario(s) finished and kept in {}; rerun the same command to "
          "resume\n",
          outcome.skipped + outcome.ran, o->out);
      return 130;
    }
    for (const auto& f : outcome.failures) std::cerr << "failed: " << f << "\n";
    std::cout << fmt::format("{} scenario(s): {} run, {} skipped, {} failed in {:.1f} s\n",
                             outcome.selected, outcome.ran, outcome.skipped, outcome.failed,
                             outcome.wall_s);
    const orch::results_layout layout{o->out};
    std::cout << "results: " << layout.results_csv().string() << "\n"
              << "summary: " << layout.summary_json().string() << "\n";
    if (so.report) std::cout << "report: " << layout.report_html().string() << "\n";
    return outcome.failed ? exit_failure : exit_ok;
  };
}

const registration reg{"sweep", "run every scenario of a study in parallel (resumable, shardable)",
                       setup, "busride sweep --executor in-process --out study"};

}  // namespace
}  // namespace busride::cli
