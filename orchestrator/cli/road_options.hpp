#pragma once
// Command-line description of a road (--road KIND and its parameters), turned into the same
// config::Road message a road file holds. Used by the simulate command.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

#include "road.pb.h"

namespace busride::cli {

struct road_cli_options {
  std::string kind = "pulse-bump";  // sine | sine-bump | pulse-bump | random | iso8608 | file
  std::string file;                 // --road-file, for kind "file"
  // Sine waviness.
  double amplitude_m = 0.02;
  double wavelength_m = 5.0;
  // Bumps: the source's test-track pulse bump is 200 mm long and 60 mm high; the sine hump
  // defaults to a typical 3.7 m long, 75 mm high round-top speed hump when no size is given.
  double bump_height_m = 0.06;
  double bump_length_m = 0.2;
  bool bump_height_given = false;
  bool bump_length_given = false;
  double bump_lead_in_m = 5.0;   // front wheel meets the bump after this distance
  double bump_position_m = 0.0;  // absolute road coordinate, overrides the lead-in when given
  bool bump_position_given = false;
  std::string bump_tracks = "both";  // both | left | right
  // Random sum of sines (seeded random set).
  unsigned random_count = 200;
  double random_min_wavelength_m = 0.5;
  double random_max_wavelength_m = 50.0;
  double random_rms_m = 0.005;
  // ISO 8608.
  std::string iso_class = "C";
  double iso_min_frequency_cpm = 0.01;
  double iso_max_frequency_cpm = 10.0;
  unsigned iso_terms = 1000;
  // Random kinds.
  std::uint64_t seed = 1;
  std::string tracks = "independent";  // independent | coherent | correlated
  double correlation = 0.5;            // for --tracks correlated
};

// Adds --road and its options to `app`, bound to `options`.
void add_road_options(CLI::App& app, road_cli_options& options);

// The Road message for the options (kind "file" loads --road-file). Throws common::input_error
// naming the option on bad values.
config::Road road_config_from_cli(const road_cli_options& options);

}  // namespace busride::cli
