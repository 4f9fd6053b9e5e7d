// Road files: the shipped examples load; bad values are rejected with file, line and field;
// the command-line options produce the same Road message.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "busride/common/error.hpp"
#include "busride/road/road.hpp"
#include "cli/road_options.hpp"
#include "road.pb.h"

namespace busride::road {
namespace {

namespace fs = std::filesystem;

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(BUSRIDE_BINARY_DIR) / "road_test_files";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

// The error message for loading `text`; fails the test when nothing is thrown.
std::string load_error(const std::string& name, const std::string& text) {
  const auto path = write_temp(name, text);
  try {
    load_road(path);
  } catch (const common::input_error& e) {
    return e.what();
  }
  ADD_FAILURE() << name << " was accepted";
  return {};
}

TEST(RoadFiles, ShippedExamplesLoad) {
  const fs::path dir = fs::path(BUSRIDE_CONFIG_DIR) / "roads";
  for (const char* f : {"sine-waviness.textproto", "sine-bump.textproto", "pulse-bump.textproto",
                        "random.textproto", "iso-c.textproto"}) {
    EXPECT_NO_THROW(load_road(dir / f)) << f;
  }
  // The test-track pulse bump: 60 mm at 0.1 m into the bump, placed after a 5 m lead-in.
  const auto pulse = load_road(dir / "pulse-bump.textproto");
  EXPECT_NEAR(pulse.elevation(left_track, 5.1), 0.06, 1e-15);
  EXPECT_NEAR(pulse.elevation(right_track, 5.1), 0.06, 1e-15);
}

TEST(RoadFiles, BadValuesNameFileLineAndField) {
  struct bad {
    std::string name, text, field, line;
  };
  const std::vector<bad> cases = {
      {"neg_height.textproto",
       "pulse_bump {\n  length_m: 0.2\n  height_m: -0.06\n  lead_in_m: 1\n}\n",
       "pulse_bump.height_m", ":3:"},
      {"zero_length.textproto",
       "sine_bump {\n  height_m: 0.06\n  length_m: 0\n  position_m: 1\n}\n", "sine_bump.length_m",
       ":3:"},
      {"no_place.textproto", "sine_bump {\n  height_m: 0.06\n  length_m: 3\n}\n", "sine_bump",
       ":1:"},
      {"lambda.textproto", "sine {\n  amplitude_m: 0.01\n  wavelength_m: -2\n}\n",
       "sine.wavelength_m", ":3:"},
      {"nan.textproto", "sine {\n  amplitude_m: nan\n  wavelength_m: 2\n}\n", "sine.amplitude_m",
       ":2:"},
      {"inf.textproto", "name: \"x\"\nsine {\n  amplitude_m: 0.01\n  wavelength_m: inf\n}\n",
       "sine.wavelength_m", ":4:"},
      {"class.textproto", "iso8608 {\n  road_class: \"Z\"\n}\n", "iso8608.road_class", ":2:"},
      {"band.textproto",
       "iso8608 {\n  road_class: \"C\"\n  min_frequency_cpm: 5\n  max_frequency_cpm: 1\n}\n",
       "iso8608.max_frequency_cpm", ":4:"},
      {"n1zero.textproto", "iso8608 {\n  road_class: \"C\"\n  min_frequency_cpm: 0\n}\n",
       "iso8608.min_frequency_cpm", ":3:"},
      {"terms.textproto", "iso8608 {\n  road_class: \"C\"\n  terms: 0\n}\n", "iso8608.terms",
       ":3:"},
      {"rho.textproto", "iso8608 { road_class: \"B\" }\ntracks: CORRELATED\ncorrelation: 1.5\n",
       "correlation", ":3:"},
      {"indep_bump.textproto",
       "pulse_bump { height_m: 0.06 length_m: 0.2 lead_in_m: 2 }\n\ntracks: INDEPENDENT\n",
       "tracks", ":3:"},
      {"step.textproto", "iso8608 { road_class: \"A\" }\ntable_step_m: 0.5\n", "table_step_m",
       ":2:"},
      {"random_band.textproto",
       "random {\n  count: 10\n  min_wavelength_m: 5\n  max_wavelength_m: 2\n  rms_m: 0.01\n}\n",
       "random.max_wavelength_m", ":4:"},
      {"component.textproto",
       "random {\n  components { amplitude_m: 0.01 wavelength_m: 2 }\n"
       "  components { amplitude_m: 0.01 wavelength_m: 0 }\n}\n",
       "random.components[1].wavelength_m", ":3:"},
  };
  for (const auto& c : cases) {
    const std::string msg = load_error(c.name, c.text);
    EXPECT_NE(msg.find(c.name + c.line), std::string::npos) << msg;
    EXPECT_NE(msg.find("'" + c.field + "'"), std::string::npos) << msg;
  }
  // No kind at all, and a syntax error (reported by the parser with its position).
  EXPECT_NE(load_error("empty.textproto", "seed: 3\n").find("no road kind"), std::string::npos);
  const std::string syntax = load_error("syntax.textproto", "sine {\n  amplitud_m: 1\n}\n");
  EXPECT_NE(syntax.find("syntax.textproto:2:"), std::string::npos) << syntax;
  // from_config names what it is given as the source.
  config::Road c;
  c.mutable_sine()->set_wavelength_m(0);
  try {
    road_model::from_config(c, "scenario.textproto");
    ADD_FAILURE();
  } catch (const common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.textproto: field 'sine.wavelength_m'"),
              std::string::npos)
        << e.what();
  }
}

TEST(RoadCli, DefaultsAreTheSourceTestTrackPulseBump) {
  CLI::App app;
  cli::road_cli_options o;
  cli::add_road_options(app, o);
  app.parse(std::vector<std::string>{});  // CLI11 takes arguments reversed; none here
  const auto road = cli::road_config_from_cli(o);
  ASSERT_TRUE(road.has_pulse_bump());
  EXPECT_EQ(road.pulse_bump().height_m(), 0.06);
  EXPECT_EQ(road.pulse_bump().length_m(), 0.2);
  EXPECT_TRUE(road.pulse_bump().has_lead_in_m());
}

TEST(RoadCli, OptionsBuildEachKind) {
  const auto parse = [](std::vector<std::string> args) {
    CLI::App app;
    cli::road_cli_options o;
    cli::add_road_options(app, o);
    std::reverse(args.begin(), args.end());
    app.parse(args);
    return cli::road_config_from_cli(o);
  };
  auto iso =
      parse({"--road", "iso8608", "--iso-class", "E", "--seed", "17", "--tracks", "coherent"});
  ASSERT_TRUE(iso.has_iso8608());
  EXPECT_EQ(iso.iso8608().road_class(), "E");
  EXPECT_EQ(iso.seed(), 17u);
  EXPECT_EQ(iso.tracks(), config::COHERENT);
  auto sine = parse({"--road", "sine", "--amplitude-m", "0.03", "--wavelength-m", "4"});
  EXPECT_EQ(sine.sine().amplitude_m(), 0.03);
  EXPECT_EQ(sine.sine().wavelength_m(), 4.0);
  auto hump = parse({"--road", "sine-bump", "--bump-position-m", "12", "--bump-tracks", "left"});
  EXPECT_EQ(hump.sine_bump().position_m(), 12.0);
  EXPECT_EQ(hump.tracks(), config::LEFT_ONLY);
  auto file = parse({"--road", "file", "--road-file",
                     std::string(BUSRIDE_CONFIG_DIR) + "/roads/iso-c.textproto"});
  EXPECT_EQ(file.iso8608().road_class(), "C");
  // Bad values name the option.
  try {
    parse({"--road", "pulse-bump", "--bump-length-m", "-1"});
    ADD_FAILURE();
  } catch (const common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("--bump-length-m"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse({"--road", "file"}), common::input_error);
  EXPECT_THROW(parse({"--road", "iso8608", "--iso-class", "Q"}), CLI::ValidationError);
}

}  // namespace
}  // namespace busride::road
