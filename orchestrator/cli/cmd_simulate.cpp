// busride simulate: the whole chain in this process, written as one time-series CSV.
#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>

#include "busride/orchestration/chain.hpp"
#include "cli/command.hpp"
#include "cli/scenario_options.hpp"

namespace busride::cli {
namespace {

struct simulate_options {
  scenario_cli_options scenario;
  std::string out;
};

runner setup(CLI::App& app) {
  auto o = std::make_shared<simulate_options>();
  add_scenario_options(app, o->scenario);
  app.add_option("--out", o->out, "output CSV (time_s, <seat>.<point>.<quantity>...)")->required();
  return [o] {
    const auto s = scenario_from_cli(o->scenario);
    const auto start = std::chrono::steady_clock::now();
    const auto series = orchestration::run_in_process(s);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    orchestration::write_csv(series, o->out);
    spdlog::info("simulated {} steps of {} seat(s) in {:.3f} s; wrote {}", s.steps(),
                 s.seats.size(), wall, o->out);
    return exit_ok;
  };
}

const registration reg{"simulate", "simulate one scenario in this process and write a CSV", setup};

}  // namespace
}  // namespace busride::cli
