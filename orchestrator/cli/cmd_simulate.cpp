// busride simulate: the whole chain in this process, written as one time-series CSV.
#include <spdlog/spdlog.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

#include "busride/chain/chain.hpp"
#include "busride/evaluator/evaluator_stage.hpp"
#include "busride/farm/results.hpp"
#include "cli/command.hpp"
#include "cli/scenario_options.hpp"

namespace busride::cli {
namespace {

struct simulate_options {
  scenario_cli_options scenario;
  std::string out;
  bool states = false;
};

// The seat responses at a glance: ISO 2631-1 figures of every body point (Wk, vertical), then
// of every rated floor (its own figures: Wk on z, Wd on x and y, the vector sums), as `evaluate`
// of the CSV gives them. A figure the ratings lack is an error, never a printed 0.
void print_summary(std::ostream& os, const std::vector<orchestration::metric_row>& rows) {
  std::map<std::pair<std::string, std::string>, std::map<std::string, double>> table;
  std::vector<std::pair<std::string, std::string>> order;
  for (const auto& r : rows) {
    const auto key = std::make_pair(r.seat, r.point);
    if (!table.count(key)) order.push_back(key);
    table[key][r.metric] = r.value;
  }
  auto get = [&](const std::pair<std::string, std::string>& key, const std::string& metric) {
    const auto& m = table.at(key);
    const auto it = m.find(metric);
    if (it == m.end())
      throw std::logic_error("no " + metric + " for " + key.first + "." + key.second);
    return it->second;
  };
  const auto is_floor = [](const auto& key) { return key.second == evaluator::floor_point; };
  os << fmt::format("{:<18} {:<8} {:>10} {:>12} {:>10} {:>8}\n", "seat", "point", "a_w m/s^2",
                    "VDV m/s^1.75", "MTVV m/s^2", "crest");
  for (const auto& key : order)
    if (!is_floor(key))
      os << fmt::format("{:<18} {:<8} {:>10.4f} {:>12.4f} {:>10.4f} {:>8.2f}\n", key.first,
                        key.second, get(key, "a_w"), get(key, "vdv"), get(key, "mtvv"),
                        get(key, "crest_factor"));
  // The seat surfaces (ISO 10326-1 SEAT, travel, ISO 2631-5), where the model has its seat.
  const auto has = [&](const auto& key, const char* metric) {
    return table.at(key).count(metric) > 0;
  };
  bool surface_header = false;
  for (const auto& key : order) {
    if (key.second != evaluator::seat_point || !has(key, "seat_pct")) continue;
    if (!surface_header)
      os << fmt::format("{:<18} {:>7} {:>8} {:>10} {:>11} {:>9} {:>9} {:>7} {:>13}\n", "seat",
                        "SEAT %", "VDV %", "travel mm", "(peak mm)", "D_z m/s2", "S_ed MPa", "R",
                        "over limit mm");
    surface_header = true;
    os << fmt::format(
        "{:<18} {:>7.1f} {:>8.1f} {:>10.2f} {:>11.2f} {:>9.3f} {:>9.3f} {:>7.3f} {:>13}\n",
        key.first, get(key, "seat_pct"), get(key, "seat_vdv_pct"), 1e3 * get(key, "travel_rms_m"),
        1e3 * get(key, "travel_peak_m"), get(key, "shock_d_z_mps2"), get(key, "shock_s_ed_mpa"),
        get(key, "shock_r"),
        has(key, "travel_over_limit_m")
            ? fmt::format("{:.2f} ({:g}x)", 1e3 * get(key, "travel_over_limit_m"),
                          get(key, "travel_limit_exceedances"))
            : std::string("-"));
  }
  if (std::none_of(order.begin(), order.end(), is_floor)) return;
  os << fmt::format("{:<18} {:<8} {:>10} {:>10} {:>10} {:>12} {:>12}\n", "seat", "point",
                    "a_wz m/s^2", "a_wx m/s^2", "a_wy m/s^2", "a_v comfort", "a_v health");
  for (const auto& key : order)
    if (is_floor(key))
      os << fmt::format("{:<18} {:<8} {:>10.4f} {:>10.4f} {:>10.4f} {:>12.4f} {:>12.4f}\n",
                        key.first, key.second, get(key, "a_wz"), get(key, "a_wx"), get(key, "a_wy"),
                        get(key, "a_v_comfort"), get(key, "a_v_health"));
}

runner setup(CLI::App& app) {
  auto o = std::make_shared<simulate_options>();
  add_scenario_options(app, o->scenario);
  app.add_option("--out", o->out,
                 "output CSV (time_s, <seat>.<point>.<quantity>...); - for standard output")
      ->required();
  app.add_flag("--states", o->states,
               "also write the vehicle's generalized coordinates and velocities (body.heave, "
               "body.pitch, ..., and .rate)");
  return [o] {
    const auto s = scenario_from_cli(o->scenario);
    const auto start = std::chrono::steady_clock::now();
    // Streamed to the CSV and the metrics as the chain computes: memory does not grow with the
    // duration (an 8-hour exposure runs like a 5 s one).
    orchestration::csv_sink csv(o->out);
    const auto ratings = orchestration::run_in_process(s, csv, {.states = o->states, .rate = true});
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // With the CSV on standard output the table goes to standard error.
    print_summary(o->out == "-" ? std::cerr : std::cout, ratings);
    spdlog::info("simulated {} steps of {} seat(s) in {:.3f} s; wrote {}", s.steps(),
                 s.seats.size(), wall, o->out);
    return exit_ok;
  };
}

const registration reg{"simulate", "simulate one scenario in this process and write a CSV", setup,
                       "busride simulate --seats row3 --duration-s 2 --out h.csv"};

}  // namespace
}  // namespace busride::cli
