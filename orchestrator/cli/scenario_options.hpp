#pragma once
// Command-line options that describe one scenario (shared by `simulate` and `run`).
#include <CLI/CLI.hpp>

#include <string>

#include "busride/scenario/scenario.hpp"
#include "cli/road_options.hpp"

namespace busride::cli {

struct scenario_cli_options {
  std::string scenario_file;  // --scenario: a config::Scenario file replaces the options below
  std::string preset = "county29";
  std::string seat_layout;  // default: the preset's name
  std::string occupant = "source-4dof";
  road_cli_options road;
  double speed_kmh = 20.0;
  std::string seats = "front_passenger,row3";
  double duration_s = 5.0;
  double rate_hz = 1000.0;
  std::string integrator = "exact";
  std::string coupling = "one-way";
  std::string body_weighting = "wk";
};

void add_scenario_options(CLI::App& app, scenario_cli_options& options);
common::scenario scenario_from_cli(const scenario_cli_options& options);

}  // namespace busride::cli
