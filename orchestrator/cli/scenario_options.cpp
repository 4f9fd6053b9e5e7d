#include "cli/scenario_options.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "busride/common/error.hpp"
#include "busride/evaluator/weighting.hpp"
#include "busride/farm/scenario_text.hpp"

namespace busride::cli {
namespace {

// Every run is rated: a rate the ISO 2631-1 weighting filters cannot take is refused before
// anything runs, not after the whole simulation.
void check_rating_rate(double rate_hz, const std::string& where) {
  namespace ev = evaluator;
  if (rate_hz < ev::min_sample_rate_hz || rate_hz > ev::max_sample_rate_hz)
    throw common::input_error(
        where, fmt::format("{:g} Hz is outside the rates the ISO 2631-1 weighting filters "
                           "support ({:g} Hz to {:g} Hz)",
                           rate_hz, ev::min_sample_rate_hz, ev::max_sample_rate_hz));
}

}  // namespace

void add_scenario_options(CLI::App& app, scenario_cli_options& o) {
  app.add_option("--scenario", o.scenario_file,
                 "scenario file (text-format config::Scenario, configs/schema/scenario.proto); "
                 "replaces the scenario options");
  app.add_option("--preset", o.preset, "vehicle preset name (configs/vehicles/) or file path")
      ->capture_default_str();
  app.add_option("--seat-layout", o.seat_layout,
                 "seat layout name (configs/seats/) or file path; default: the preset's name");
  app.add_option("--occupant", o.occupant, "occupant model name (configs/occupants/) or file path")
      ->capture_default_str();
  add_road_options(app, o.road);
  app.add_option("--speed-kmh", o.speed_kmh, "vehicle speed, km/h")->capture_default_str();
  app.add_option("--seats", o.seats, "comma-separated seat ids of the layout")
      ->capture_default_str();
  app.add_option("--duration-s", o.duration_s, "simulated time, s")->capture_default_str();
  app.add_option("--rate-hz", o.rate_hz, "communication/sample rate, Hz (step h = 1/rate)")
      ->capture_default_str();
  app.add_option("--integrator", o.integrator, "cvode | exact")
      ->check(CLI::IsMember({"cvode", "exact"}))
      ->capture_default_str();
  app.add_option("--coupling", o.coupling, "one-way | two-way (seat force back into the vehicle)")
      ->check(CLI::IsMember({"one-way", "two-way"}))
      ->capture_default_str();
  app.add_option("--body-weighting", o.body_weighting,
                 "vertical weighting of the body points: wk (ISO 2631-1) | wb (BS 6841:1987)")
      ->check(CLI::IsMember({"wk", "wb"}))
      ->capture_default_str();
}

common::scenario scenario_from_cli(const scenario_cli_options& o) {
  if (!o.scenario_file.empty()) {
    auto s = orchestration::load_scenario(o.scenario_file);
    check_rating_rate(1e9 / static_cast<double>(s.step_ns), o.scenario_file + ": rate_hz");
    return s;
  }
  common::scenario s;
  s.vehicle = o.preset;
  s.seat_layout = o.seat_layout.empty() ? o.preset : o.seat_layout;
  s.occupant = o.occupant;
  s.road = road_config_from_cli(o.road);
  s.speed_kmh = o.speed_kmh;
  s.seats.clear();
  std::stringstream list(o.seats);
  for (std::string id; std::getline(list, id, ',');) {
    if (id.empty()) continue;
    if (std::find(s.seats.begin(), s.seats.end(), id) != s.seats.end())
      throw common::input_error("--seats", "seat '" + id + "' is given twice");
    s.seats.push_back(id);
  }
  if (s.seats.empty()) throw common::input_error("--seats", "no seat given");
  if (std::isfinite(o.rate_hz) && o.rate_hz > 0) check_rating_rate(o.rate_hz, "--rate-hz");
  try {
    s.duration_ns = common::seconds_to_ns(o.duration_s);
    s.step_ns = common::step_from_rate_hz(o.rate_hz);
  } catch (const std::invalid_argument& e) {
    throw common::input_error("--duration-s/--rate-hz", e.what());
  }
  s.method = linear::parse_integrator(o.integrator);
  s.coupling_mode = common::parse_coupling(o.coupling);
  s.body_weighting = o.body_weighting;
  common::validate(s);
  return s;
}

}  // namespace busride::cli
