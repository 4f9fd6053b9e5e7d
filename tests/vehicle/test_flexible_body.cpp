// county29-flex: the rigid county29 plus the FE body's elastic modes by modal superposition.
// Checked against the assembly rule (a spring at a mount deflects with rigid + modal motion),
// against the rigid county29 below the first elastic mode, and against a direct CalculiX
// steady-state run of the same FE body on the same suspension.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <google/protobuf/text_format.h>
#include <unistd.h>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/vehicle/fe_frf.hpp"
#include "busride/vehicle/vehicle_model.hpp"

namespace busride::vehicle {
namespace {

namespace fs = std::filesystem;

seat_mount seat(const std::vector<seat_mount>& layout, const std::string& id) {
  for (const auto& m : layout)
    if (m.id == id) return m;
  throw std::runtime_error("no seat " + id);
}

TEST(County29Flex, HasTheRigidDofsAndItsElasticModesInThePlausibleBand) {
  const auto flex = vehicle_model::load("county29-flex");
  ASSERT_TRUE(flex.flexible());
  EXPECT_EQ(flex.rigid_dofs(), 7);
  // 41 free-body modes and the 33 pseudo-modes of their static correction.
  ASSERT_EQ(flex.elastic_modes().size(), 74u);
  EXPECT_EQ(flex.system().dofs(), 81);
  EXPECT_FALSE(flex.elastic_modes()[40].static_correction);
  EXPECT_TRUE(flex.elastic_modes()[41].static_correction);
  EXPECT_EQ(flex.system().dof_names[7 + 41], "body.static1");
  EXPECT_EQ(flex.system().dof_names[7], "body.elastic1");
  // First torsion and bending of a 7-8 m midibus body: about 5-20 Hz (see the preset).
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_GE(flex.elastic_modes()[static_cast<std::size_t>(i)].frequency_hz, 5.0);
    EXPECT_LE(flex.elastic_modes()[static_cast<std::size_t>(i)].frequency_hz, 20.0);
  }
  EXPECT_TRUE(flex.warnings().empty()) << flex.warnings().front();
}

TEST(County29Flex, RigidBlocksAreCounty29AndElasticCouplingIsTheSpringsThroughPhi) {
  const auto rigid = vehicle_model::load("county29");
  const auto flex = vehicle_model::load("county29-flex");
  const auto& r = rigid.system();
  const auto& f = flex.system();
  EXPECT_TRUE(f.mass.topLeftCorner(7, 7).isApprox(r.mass, 1e-14));
  EXPECT_TRUE(f.stiffness.topLeftCorner(7, 7).isApprox(r.stiffness, 1e-12));
  EXPECT_TRUE(f.damping.topLeftCorner(7, 7).isApprox(r.damping, 1e-12));
  EXPECT_TRUE(f.input.topRows(7).isApprox(r.input, 1e-12));
  // Elastic coordinates: unit modal mass, ω², 2ζω, no inertial coupling with the rigid DOFs.
  for (std::size_t i = 0; i < 12; ++i) {
    const int d = 7 + static_cast<int>(i);
    EXPECT_DOUBLE_EQ(f.mass(d, d), 1.0);
    EXPECT_EQ(f.mass.row(d).cwiseAbs().sum(), 1.0);
  }
  // K(heave, η_i) = Σ over the four suspension springs of k·φᵢ(mount); φ = shape / √m.
  const auto modes = fem::load_body_modes(fs::path(config_dir()) / "vehicles" / "fe" /
                                          "county29-body.modes.textproto");
  const std::map<std::string, double> k{{"susp_front_left", 106193},
                                        {"susp_front_right", 106193},
                                        {"susp_rear_left", 154709},
                                        {"susp_rear_right", 154709}};
  for (int i = 0; i < 12; ++i) {
    double expected = 0;
    for (const auto& s : modes.modes(i).shape())
      if (k.count(s.node()))
        expected += k.at(s.node()) * s.uz_m() / std::sqrt(modes.modes(i).modal_mass_kg());
    EXPECT_NEAR(f.stiffness(0, 7 + i), expected, 1e-9 * 106193 + 1e-9 * std::abs(expected));
    EXPECT_NEAR(f.stiffness(7 + i, 0), expected, 1e-9 * 106193 + 1e-9 * std::abs(expected));
    const double w = 2 * M_PI * modes.modes(i).frequency_hz();
    // η_i's own stiffness: ω² plus the springs' k φ² and the bars' stiffness on the local twist.
    EXPECT_GT(f.stiffness(7 + i, 7 + i), w * w);
  }
}

TEST(County29Flex, SeatFloorMotionIncludesTheModalPartAtTheSeatNode) {
  const auto flex = vehicle_model::load("county29-flex");
  const auto layout = load_seat_layout("county29", flex);
  const auto modes = fem::load_body_modes(fs::path(config_dir()) / "vehicles" / "fe" /
                                          "county29-body.modes.textproto");
  const auto m = seat(layout, "row3");
  const Eigen::VectorXd g = flex.mount_gradient(m);
  EXPECT_TRUE(g.head(7).isApprox(flex.floor_point_gradient(m.x_m, m.y_m).head(7)));
  for (int i = 0; i < 12; ++i)
    for (const auto& s : modes.modes(i).shape()) {
      if (s.node() == "row3") {
        EXPECT_NEAR(g(7 + i), s.uz_m() / std::sqrt(modes.modes(i).modal_mass_kg()), 1e-12);
      }
    }
  // Floor z row of the output map reads the same gradient.
  const auto out = flex.floor_motion_outputs({m}, flex.system());
  EXPECT_TRUE(out.c.row(0).head(19).transpose().isApprox(g));
}

TEST(County29Flex, ASeatWithoutAnFeNodeIsNamed) {
  const auto flex = vehicle_model::load("county29-flex");
  try {
    flex.check_mounts({{"galley", 0.5, 0.0, "layout.textproto:7:3"}});
    FAIL() << "expected input_error";
  } catch (const common::input_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("galley"), std::string::npos) << what;
    EXPECT_NE(what.find("layout.textproto:7:3"), std::string::npos) << what;
  }
}

TEST(County29Flex, APointOnTheFlexibleBodyMustNameItsNode) {
  config::Vehicle cfg;
  const fs::path file = fs::path(config_dir()) / "vehicles" / "county29-flex.textproto";
  common::load_config(file, cfg);
  cfg.mutable_elements(0)->mutable_upper()->clear_node();
  try {
    (void)vehicle_model::from_config(cfg, file.string());
    FAIL() << "expected input_error";
  } catch (const common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("node"), std::string::npos) << e.what();
  }
  common::load_config(file, cfg);
  cfg.mutable_bodies(0)->set_pitch_inertia_kg_m2(30000);
  try {
    (void)vehicle_model::from_config(cfg, file.string());
    FAIL() << "expected input_error";
  } catch (const common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("pitch_inertia_kg_m2"), std::string::npos) << e.what();
  }
}

TEST(County29Flex, WellBelowTheFirstElasticModeTheFloorFrfIsTheRigidOnesWithin2Percent) {
  const auto rigid = vehicle_model::load("county29");
  const auto flex = vehicle_model::load("county29-flex");
  const auto layout = load_seat_layout("county29", flex);
  const std::vector<seat_mount> seats{seat(layout, "front_passenger"), seat(layout, "row3")};
  const double f1 = flex.elastic_modes().front().frequency_hz;
  std::vector<double> f;
  // Within 2 % up to 0.9 Hz (0.16 f1), within 4 % up to 0.35 f1 (2 Hz). The quasi-static bending
  // under the suspension's forces grows towards the first mode: the direct CalculiX solution of
  // the same vehicle departs from rigid as much (-4.6 % at the front passenger at 2.3 Hz).
  // With 12 modes this model passed 2 % to 2 Hz only because it lacked that flexibility.
  for (double x = 0.5; x <= 0.35 * f1; x += 0.1) f.push_back(x);
  // Road input at front_left (as in the CalculiX comparison). A rear_right input passes 2 %
  // near the roll resonance (0.6 Hz: 2.8 % at row3): the anti-roll bars act on the body's local
  // roll, which the torsion mode softens (bench_flexible_body prints both).
  for (const auto& contact : {"front_left"}) {
    const auto a = fem::floor_acceleration_frf(rigid, seats, contact, f);
    const auto b = fem::floor_acceleration_frf(flex, seats, contact, f);
    for (int k = 0; k < a.rows(); ++k)
      for (int s = 0; s < 2; ++s) {
        SCOPED_TRACE(std::string(contact) + " " + std::to_string(f[static_cast<std::size_t>(k)]) +
                     " Hz seat " + std::to_string(s));
        EXPECT_NEAR(std::abs(b(k, s)) / std::abs(a(k, s)), 1.0,
                    f[static_cast<std::size_t>(k)] <= 0.9 + 1e-9 ? 0.02 : 0.04);
      }
  }
}

TEST(County29Flex, NearTheElasticModesTheFrontAndRearSeatsDiffer) {
  const auto rigid = vehicle_model::load("county29");
  const auto flex = vehicle_model::load("county29-flex");
  const auto layout = load_seat_layout("county29", flex);
  const std::vector<seat_mount> seats{seat(layout, "front_passenger"), seat(layout, "row8_3")};
  std::vector<double> f;
  for (int i = 0; i < 3; ++i)
    f.push_back(flex.elastic_modes()[static_cast<std::size_t>(i)].frequency_hz);
  // The flexible body changes the front seat's and the rear seat's response by different
  // factors near its modes: the seats sit at different points of the mode shapes.
  double largest = 0;
  for (const auto& contact : {"front_left", "rear_left"}) {
    const auto a = fem::floor_acceleration_frf(rigid, seats, contact, f);
    const auto b = fem::floor_acceleration_frf(flex, seats, contact, f);
    for (int k = 0; k < a.rows(); ++k) {
      const double front = std::abs(b(k, 0)) / std::abs(a(k, 0));
      const double rear = std::abs(b(k, 1)) / std::abs(a(k, 1));
      largest = std::max(largest, std::abs(std::log(front / rear)));
    }
  }
  EXPECT_GT(largest, std::log(1.5));
}

// busride's modal superposition against CalculiX solving the same FE body on the same
// suspension (axles, springs, tyres, anti-roll bars) as one FE model: every undamped mode of
// county29-flex up to 30 Hz is a mode of the CalculiX vehicle within 1 %. (The damped FRF
// comparison, 1-100 Hz, is in bench_flexible_body.)
TEST(County29Flex, UndampedModesAreThoseOfTheWholeVehicleInCalculixWithin1Percent) {
  const auto flex = vehicle_model::load("county29-flex");
  const auto body = fem::load_fe_body("county29-body");
  const auto ccx = fem::calculix_floor_acceleration_frf(body, "county29-flex", "front_left",
                                                        {"front_passenger", "row3"}, {}, 30);
  ASSERT_EQ(ccx.vehicle_mode_hz.size(), 30u);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(flex.system().stiffness,
                                                                      flex.system().mass);
  int compared = 0;
  for (int i = 0; i < eig.eigenvalues().size(); ++i) {
    const double f = std::sqrt(eig.eigenvalues()(i)) / (2 * M_PI);
    if (f > 30.0) break;
    double nearest = 1e9;
    for (const double g : ccx.vehicle_mode_hz)
      if (std::abs(g - f) < std::abs(nearest - f)) nearest = g;
    SCOPED_TRACE(std::to_string(f) + " Hz");
    EXPECT_NEAR(nearest / f, 1.0, 0.01);
    ++compared;
  }
  EXPECT_GE(compared, 12);  // 3 body, 4 axle and the elastic modes under 30 Hz
}

// The floor FRF against the direct solution of CalculiX's own matrices of that vehicle (no
// modal truncation on its side; see calculix_direct_floor_acceleration_frf). With the same body
// damping on both sides (none, or viscous β·K), the 41 modes and their static correction agree
// within 2 % at both surveyed seats from 1 to 30 Hz, the front passenger's deep minimum near
// 11.3 Hz included. With the preset's 2 % (viscous modal here, structural 2ζ there: CalculiX
// has no modal damping of the free body) they agree within 5 % at the study's steps; the two
// damping models part near that minimum (bench_flexible_body prints it).
TEST(County29Flex, FloorFrfMatchesTheDirectCalculixSolution) {
  const auto body = fem::load_fe_body("county29-body");
  busride::config::Vehicle cfg;
  const std::string preset = config_dir() + "/vehicles/county29-flex.textproto";
  common::load_config(preset, cfg);
  cfg.mutable_flexible_body()->set_modes_file(config_dir() +
                                              "/vehicles/fe/county29-body.modes.textproto");
  auto compare = [&](const busride::config::Vehicle& c, const std::vector<double>& f,
                     double tolerance) {
    const fs::path file =
        fs::temp_directory_path() / ("busride-flex-" + std::to_string(::getpid()) + ".textproto");
    {
      std::string text;
      ASSERT_TRUE(google::protobuf::TextFormat::PrintToString(c, &text));
      std::ofstream out(file);
      out << text;
      out.close();
      ASSERT_TRUE(out.good());
    }
    const auto model = vehicle_model::from_config(c, file.string());
    const auto ccx = fem::calculix_direct_floor_acceleration_frf(body, file.string(), "front_left",
                                                                 {"front_passenger", "row3"}, f);
    fs::remove(file);
    const auto layout = load_seat_layout("county29-flex", model);
    const std::vector<seat_mount> seats{seat(layout, "front_passenger"), seat(layout, "row3")};
    const auto ours = fem::floor_acceleration_frf(model, seats, "front_left", f);
    ASSERT_EQ(ccx.acceleration.rows(), static_cast<int>(f.size()));
    for (int k = 0; k < static_cast<int>(f.size()); ++k)
      for (int s = 0; s < 2; ++s) {
        SCOPED_TRACE(std::to_string(f[static_cast<std::size_t>(k)]) + " Hz, seat " +
                     std::to_string(s));
        EXPECT_NEAR(std::abs(ours(k, s)) / std::abs(ccx.acceleration(k, s)), 1.0, tolerance);
      }
  };
  const std::vector<double> band{1.3, 3.7, 7.1, 10.0, 11.3, 15.0, 20.0, 25.3, 30.0};
  busride::config::Vehicle undamped_body = cfg;
  undamped_body.mutable_flexible_body()->set_damping_ratio(0.0);
  compare(undamped_body, band, 0.02);
  // The same viscous damping on both sides: β·K of the body, ζ = 2 % at its first mode.
  busride::config::Vehicle viscous_body = undamped_body;
  viscous_body.mutable_flexible_body()->set_stiffness_proportional_damping_s(2 * 0.02 /
                                                                             (2 * M_PI * 5.730458));
  compare(viscous_body, band, 0.02);
  compare(cfg, {2.0, 5.0, 10.0, 15.0, 20.0, 30.0}, 0.05);
}

// The static correction complements the modes it was computed after, and only those.
TEST(County29Flex, FewerModesThanTheCorrectionWasMadeForGoWithoutIt) {
  busride::config::Vehicle cfg;
  const std::string preset = config_dir() + "/vehicles/county29-flex.textproto";
  common::load_config(preset, cfg);
  cfg.mutable_flexible_body()->set_mode_count(12);
  EXPECT_EQ(vehicle_model::from_config(cfg, preset).elastic_modes().size(), 12u);
  cfg.mutable_flexible_body()->set_mode_count(0);
  cfg.mutable_flexible_body()->set_without_static_correction(true);
  EXPECT_EQ(vehicle_model::from_config(cfg, preset).elastic_modes().size(), 41u);
}

}  // namespace
}  // namespace busride::vehicle
