#include "cli/road_options.hpp"

#include <cmath>
#include <map>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/road/road.hpp"

namespace busride::cli {

void add_road_options(CLI::App& app, road_cli_options& o) {
  app.add_option("--road", o.kind,
                 "road kind: sine | sine-bump | pulse-bump | random | iso8608 | file")
      ->check(CLI::IsMember({"sine", "sine-bump", "pulse-bump", "random", "iso8608", "file"}))
      ->capture_default_str();
  app.add_option("--road-file", o.file,
                 "road file (text-format busride.config.Road) for --road file");
  app.add_option("--amplitude-m", o.amplitude_m, "sine waviness amplitude A (m)")
      ->capture_default_str();
  app.add_option("--wavelength-m", o.wavelength_m, "sine waviness wavelength λ (m)")
      ->capture_default_str();
  app.add_option_function<double>(
      "--bump-height-m",
      [&o](double v) {
        o.bump_height_m = v;
        o.bump_height_given = true;
      },
      "bump height H (m); default 0.06 (pulse) / 0.075 (sine hump)");
  app.add_option_function<double>(
      "--bump-length-m",
      [&o](double v) {
        o.bump_length_m = v;
        o.bump_length_given = true;
      },
      "bump length L (m); default 0.2 (pulse) / 3.7 (sine hump)");
  app.add_option("--bump-lead-in-m", o.bump_lead_in_m,
                 "distance the front wheel rolls before it meets the bump (m)")
      ->capture_default_str();
  app.add_option_function<double>(
      "--bump-position-m",
      [&o](double v) {
        o.bump_position_m = v;
        o.bump_position_given = true;
      },
      "bump start as a road coordinate s (m); overrides --bump-lead-in-m");
  app.add_option("--bump-tracks", o.bump_tracks, "which wheels meet the bump: both | left | right")
      ->check(CLI::IsMember({"both", "left", "right"}))
      ->capture_default_str();
  app.add_option("--random-count", o.random_count, "number of sines of a random road")
      ->capture_default_str();
  app.add_option("--random-min-wavelength-m", o.random_min_wavelength_m,
                 "shortest wavelength of a random road (m)")
      ->capture_default_str();
  app.add_option("--random-max-wavelength-m", o.random_max_wavelength_m,
                 "longest wavelength of a random road (m)")
      ->capture_default_str();
  app.add_option("--random-rms-m", o.random_rms_m, "r.m.s. elevation of a random road (m)")
      ->capture_default_str();
  app.add_option("--iso-class", o.iso_class, "ISO 8608 class A..H")
      ->check(CLI::IsMember({"A", "B", "C", "D", "E", "F", "G", "H"}))
      ->capture_default_str();
  app.add_option("--iso-min-frequency", o.iso_min_frequency_cpm,
                 "ISO 8608 band lower edge n1 (cycle/m)")
      ->capture_default_str();
  app.add_option("--iso-max-frequency", o.iso_max_frequency_cpm,
                 "ISO 8608 band upper edge n2 (cycle/m)")
      ->capture_default_str();
  app.add_option("--iso-terms", o.iso_terms, "number of cosines of the ISO 8608 synthesis")
      ->capture_default_str();
  app.add_option("--seed", o.seed, "seed of random roads")->capture_default_str();
  app.add_option("--tracks", o.tracks,
                 "left/right tracks of random roads: independent | coherent | correlated")
      ->check(CLI::IsMember({"independent", "coherent", "correlated"}))
      ->capture_default_str();
  app.add_option("--correlation", o.correlation,
                 "left/right correlation ρ in [0, 1] for --tracks correlated")
      ->capture_default_str();
}

namespace {

config::TrackMode random_tracks(const road_cli_options& o) {
  if (o.tracks == "coherent") return config::COHERENT;
  if (o.tracks == "correlated") return config::CORRELATED;
  if (o.tracks == "independent") return config::INDEPENDENT;
  throw common::input_error("--tracks", "unknown track mode '" + o.tracks + "'");
}

}  // namespace

config::Road road_config_from_cli(const road_cli_options& o) {
  config::Road road;
  if (o.kind == "file") {
    if (o.file.empty())
      throw common::input_error("--road-file", "--road file needs --road-file PATH");
    common::load_config(o.file, road);
    road::road_model::from_config(road, o.file);  // validates with the file named
    return road;
  }
  if (!o.file.empty())
    throw common::input_error("--road-file", "given, but --road is '" + o.kind + "', not 'file'");
  road.set_name(o.kind + " (command line)");
  if (o.kind == "sine") {
    road.mutable_sine()->set_amplitude_m(o.amplitude_m);
    road.mutable_sine()->set_wavelength_m(o.wavelength_m);
  } else if (o.kind == "sine-bump" || o.kind == "pulse-bump") {
    const bool sine = o.kind == "sine-bump";
    config::Bump* bump = sine ? road.mutable_sine_bump() : road.mutable_pulse_bump();
    bump->set_height_m(o.bump_height_given ? o.bump_height_m : (sine ? 0.075 : 0.06));
    bump->set_length_m(o.bump_length_given ? o.bump_length_m : (sine ? 3.7 : 0.2));
    if (o.bump_position_given)
      bump->set_position_m(o.bump_position_m);
    else
      bump->set_lead_in_m(o.bump_lead_in_m);
    if (o.bump_tracks == "left") road.set_tracks(config::LEFT_ONLY);
    if (o.bump_tracks == "right") road.set_tracks(config::RIGHT_ONLY);
  } else if (o.kind == "random") {
    auto* r = road.mutable_random();
    r->set_count(o.random_count);
    r->set_min_wavelength_m(o.random_min_wavelength_m);
    r->set_max_wavelength_m(o.random_max_wavelength_m);
    r->set_rms_m(o.random_rms_m);
  } else if (o.kind == "iso8608") {
    auto* iso = road.mutable_iso8608();
    iso->set_road_class(o.iso_class);
    iso->set_min_frequency_cpm(o.iso_min_frequency_cpm);
    iso->set_max_frequency_cpm(o.iso_max_frequency_cpm);
    iso->set_terms(o.iso_terms);
  } else {
    throw common::input_error("--road", "unknown road kind '" + o.kind + "'");
  }
  if (o.kind == "random" || o.kind == "iso8608") {
    road.set_seed(o.seed);
    road.set_tracks(random_tracks(o));
    if (road.tracks() == config::CORRELATED) road.set_correlation(o.correlation);
  }
  // Same validation as a file; the message names the option.
  road::validate_road(road, [](const std::string& field, int) -> std::string {
    static const std::map<std::string, std::string> option_of = {
        {"amplitude_m", "--amplitude-m"},
        {"wavelength_m", "--wavelength-m"},
        {"height_m", "--bump-height-m"},
        {"length_m", "--bump-length-m"},
        {"lead_in_m", "--bump-lead-in-m"},
        {"position_m", "--bump-position-m"},
        {"count", "--random-count"},
        {"min_wavelength_m", "--random-min-wavelength-m"},
        {"max_wavelength_m", "--random-max-wavelength-m"},
        {"rms_m", "--random-rms-m"},
        {"road_class", "--iso-class"},
        {"min_frequency_cpm", "--iso-min-frequency"},
        {"max_frequency_cpm", "--iso-max-frequency"},
        {"terms", "--iso-terms"},
        {"tracks", "--tracks"},
        {"correlation", "--correlation"}};
    const auto it = option_of.find(field);
    return "command line option " + (it == option_of.end() ? std::string("--road") : it->second);
  });
  return road;
}

}  // namespace busride::cli
