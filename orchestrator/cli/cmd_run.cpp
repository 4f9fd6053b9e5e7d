// busride run: the chain as separate DDS processes in lockstep (the orchestrator).
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <optional>

#include "busride/common/error.hpp"
#include "busride/orchestration/distributed.hpp"
#include "cli/command.hpp"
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
  bool timeseries = false;
  std::string out;
  std::string run_id;
};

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
  app.add_flag("--connect", c->connect,
               "do not spawn components: wait for already running `busride component` processes");
  app.add_flag("--timeseries", c->timeseries,
               "also collect floor motion and body responses into timeseries.csv");
  app.add_option("--out", c->out, "output directory (metrics.csv, timeseries.csv)")->required();
  return [c] {
    orchestration::run_options o;
    o.setup.s = scenario_from_cli(c->scenario);
    o.setup.grant_window = c->window;
    o.setup.timeseries = c->timeseries;
    if (c->floor_csv.empty() != c->floor_seat.empty())
      throw common::input_error("--floor-from-csv/--floor-seat", "give both or neither");
    if (!c->floor_csv.empty()) {
      o.setup.sensor_csv[c->floor_seat] = std::filesystem::absolute(c->floor_csv).string();
      o.setup.sensor_column = c->floor_column;
    }
    o.default_vendor = dds::parse_vendor(c->vendor);
    for (const auto& [kind, text] : c->vendor_override)
      if (!text.empty()) o.vendor[kind] = dds::parse_vendor(text);
    o.domain = c->domain;
    o.connect = c->connect;
    o.run_id = c->run_id;
    std::filesystem::create_directories(c->out);
    const std::filesystem::path dir(c->out);
    std::optional<orchestration::csv_sink> series;
    if (c->timeseries) o.series = &series.emplace(dir / "timeseries.csv");
    const auto r = orchestration::run_distributed(o);
    orchestration::write_metrics_csv(r.metrics, dir / "metrics.csv");
    spdlog::info("run {} (domain {}): {} steps in {:.3f} s ({:.1f} us/step), {} metrics in {}",
                 r.run_id, r.domain, r.steps, r.wall_s,
                 r.steps > 0 ? 1e6 * r.wall_s / static_cast<double>(r.steps) : 0.0,
                 r.metrics.size(), (dir / "metrics.csv").string());
    spdlog::info(
        "grant-to-completion latency over {} grants: p50 {:.0f} us, p99 {:.0f} us, max "
        "{:.0f} us",
        r.grants, r.latency_p50_us, r.latency_p99_us, r.latency_max_us);
    return exit_ok;
  };
}

const registration reg{"run", "run one scenario as separate DDS processes in lockstep", setup};

}  // namespace
}  // namespace busride::cli
