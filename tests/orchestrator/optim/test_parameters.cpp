// Parameters by path over the config messages (issue 28): selectors, patterns, bounds and the
// messages of a bad path.
#include <gtest/gtest.h>

#include <filesystem>

#include "busride/common/config_dir.hpp"
#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/optim/parameters.hpp"
#include "test_util.hpp"
#include "vehicle.pb.h"

namespace orch = busride::orchestration;
namespace cfg = busride::config;
using busride::common::input_error;

namespace {

cfg::Vehicle county29() {
  cfg::Vehicle v;
  busride::common::load_config(busride::common::config_dir() / "vehicles/county29.textproto", v);
  return v;
}

cfg::lumped_occupant_model source_4dof() {
  cfg::lumped_occupant_model m;
  busride::common::load_config(busride::common::config_dir() / "occupants/source-4dof.textproto",
                               m);
  return m;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const input_error& e) {
    return e.what();
  }
  return "no error";
}

const char* small_study = R"(
name: "tiny"
sweeps {
  name: "s"
  roads { name: "bump" preset: "sine-bump" }
  speeds_kmh: [40]
  seats: ["row3"]
  points: ["head"]
  vehicle: "county29"
  occupant: "source-4dof"
  duration_s: 1
}
)";

}  // namespace

TEST(parameters, occupant_link_selected_by_mass) {
  auto m = source_4dof();
  const auto p = orch::parse_parameter_path("occupant.links[seat].stiffness_n_per_m", "test");
  EXPECT_EQ(orch::get_parameter(m, p, "test"), 7000);
  orch::set_parameter(m, p, 8123.5, "test");
  EXPECT_EQ(m.links(0).stiffness_n_per_m(), 8123.5);
  EXPECT_EQ(m.links(1).stiffness_n_per_m(), 40000);  // the pelvis link is untouched
}

TEST(parameters, pattern_moves_every_match_and_nothing_else) {
  auto v = county29();
  const auto p =
      orch::parse_parameter_path("vehicle.elements[susp_front_*].stiffness_n_per_m", "test");
  orch::set_parameter(v, p, 1.5e5, "test");
  int changed = 0;
  for (const auto& e : v.elements()) {
    if (e.name().starts_with("susp_front_")) {
      EXPECT_EQ(e.stiffness_n_per_m(), 1.5e5) << e.name();
      ++changed;
    } else {
      EXPECT_NE(e.stiffness_n_per_m(), 1.5e5) << e.name();
    }
  }
  EXPECT_EQ(changed, 2);
  const auto one =
      orch::parse_parameter_path("vehicle.elements[susp_front_left].damping_n_s_per_m", "test");
  orch::set_parameter(v, one, 5000, "test");
  EXPECT_EQ(v.elements(0).damping_n_s_per_m(), 5000);
  EXPECT_EQ(v.elements(1).damping_n_s_per_m(), 7265);
}

TEST(parameters, bad_path_names_the_closest_valid_paths) {
  auto v = county29();
  const auto typo =
      orch::parse_parameter_path("vehicle.elements[susp_front_left].stifness_n_per_m", "--vary");
  const auto msg = message_of([&] { orch::set_parameter(v, typo, 1, "--vary"); });
  EXPECT_NE(msg.find("no field 'stifness_n_per_m'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("vehicle.elements[susp_front_left].stiffness_n_per_m"), std::string::npos)
      << msg;
  const auto none =
      orch::parse_parameter_path("vehicle.elements[susp_middle_*].stiffness_n_per_m", "--vary");
  const auto msg2 = message_of([&] { orch::set_parameter(v, none, 1, "--vary"); });
  EXPECT_NE(msg2.find("matches no element"), std::string::npos) << msg2;
  EXPECT_NE(message_of([] {
              (void)orch::parse_parameter_path("bus.mass", "--vary");
            }).find("must start with"),
            std::string::npos);
  EXPECT_NE(message_of([&] {
              orch::set_parameter(v, orch::parse_parameter_path("vehicle.elements", "x"), 1, "x");
            }).find("is a message, not a number"),
            std::string::npos);
}

TEST(parameters, bounds_the_field_cannot_take_are_refused) {
  EXPECT_NE(message_of([] {
              (void)orch::parse_design_parameter("occupant.links[seat].stiffness_n_per_m=-5:10",
                                                 "--vary");
            }).find("cannot be negative"),
            std::string::npos);
  EXPECT_NE(message_of([] {
              (void)orch::parse_design_parameter("occupant.links[seat].stiffness_n_per_m=10:5",
                                                 "--vary");
            }).find("LO must be below HI"),
            std::string::npos);
  EXPECT_NE(message_of([] {
              (void)orch::parse_design_parameter("occupant.links[seat].stiffness_n_per_m=a:5",
                                                 "--vary");
            }).find("not a finite number"),
            std::string::npos);
}

TEST(parameters, design_space_writes_configs_a_study_runs) {
  busride::test::temp_dir tmp("optim-params");
  busride::test::write_file(tmp.path / "tiny.textproto", small_study);
  const auto st = orch::load_study(tmp.path / "tiny.textproto");
  orch::design_space space(
      st,
      {orch::parse_design_parameter("occupant.links[seat].stiffness_n_per_m=3000:12000", "t"),
       orch::parse_design_parameter("vehicle.elements[susp_*].damping_n_s_per_m=2000:20000", "t")});
  ASSERT_EQ(space.start().size(), 2u);
  EXPECT_EQ(space.start()[0], 7000);
  EXPECT_EQ(space.start()[1], 7265);
  const auto changed = space.materialise({9000, 3000}, tmp.path / "eval");
  cfg::lumped_occupant_model m;
  busride::common::load_config(changed.scenarios.at(0).spec.occupant, m);
  EXPECT_EQ(m.links(0).stiffness_n_per_m(), 9000);
  cfg::Vehicle v;
  busride::common::load_config(changed.scenarios.at(0).spec.vehicle, v);
  EXPECT_EQ(v.elements(3).damping_n_s_per_m(), 3000);
  space.write_configs({9000, 3000}, tmp.path / "best");
  const auto again = orch::load_study(tmp.path / "best/study.textproto");
  ASSERT_EQ(again.scenarios.size(), 1u);
  EXPECT_EQ(again.scenarios[0].spec.seats, st.scenarios[0].spec.seats);
}

TEST(parameters, design_space_refuses_a_path_the_configs_lack) {
  busride::test::temp_dir tmp("optim-params-bad");
  busride::test::write_file(tmp.path / "tiny.textproto", small_study);
  const auto st = orch::load_study(tmp.path / "tiny.textproto");
  const auto msg = message_of([&] {
    orch::design_space space(
        st, {orch::parse_design_parameter("occupant.links[neck].stiffness_n_per_m=1:2", "--vary")});
  });
  EXPECT_NE(msg.find("matches no element"), std::string::npos) << msg;
  EXPECT_NE(msg.find("occupant.links[seat].stiffness_n_per_m"), std::string::npos) << msg;
}
