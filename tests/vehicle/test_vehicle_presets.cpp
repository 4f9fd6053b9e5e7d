// Shipped presets: county29 physically consistent, source-appendix flagged, seat layout valid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "busride/vehicle/vehicle_model.hpp"

namespace busride::vehicle {
namespace {

bool any_warning_contains(const vehicle_model& m, const std::string& needle) {
  const auto w = m.warnings();
  return std::any_of(w.begin(), w.end(),
                     [&](const std::string& s) { return s.find(needle) != std::string::npos; });
}

TEST(County29, TotalMassIsTheGrossMass) {
  const auto model = vehicle_model::load("county29");
  EXPECT_DOUBLE_EQ(model.total_mass_kg(), 6900.0);  // study app. 2.1 full load
}

TEST(County29, BodyModesAtMost2p5HzAndWheelHopBetween7And14Hz) {
  const auto model = vehicle_model::load("county29");
  const auto modes = model.modes();
  ASSERT_EQ(modes.size(), 7u);
  int body = 0, wheel = 0;
  for (const auto& m : modes) {
    SCOPED_TRACE(m.dominant_dof);
    EXPECT_GT(m.mode.damping_ratio, 0.0);
    EXPECT_LT(m.mode.damping_ratio, 1.0);
    if (m.dominant_dof.rfind("body.", 0) == 0) {
      ++body;
      EXPECT_LE(m.mode.undamped_frequency_hz, 2.5);
      EXPECT_GE(m.mode.undamped_frequency_hz, 0.2);
    } else {
      ++wheel;
      EXPECT_GE(m.mode.undamped_frequency_hz, 7.0);
      EXPECT_LE(m.mode.undamped_frequency_hz, 14.0);
    }
  }
  EXPECT_EQ(body, 3);
  EXPECT_EQ(wheel, 4);
}

TEST(County29, StaticDeflectionUnderGravityReproducesTheAxleLoads) {
  const auto model = vehicle_model::load("county29");
  const auto& sys = model.system();
  const double g = 9.81;
  // Gravity on every heave DOF: −m g (mass is the heave diagonal entry of M).
  Eigen::VectorXd f = Eigen::VectorXd::Zero(sys.dofs());
  for (int i = 0; i < sys.dofs(); ++i)
    if (sys.dof_names[i].size() > 6 &&
        sys.dof_names[i].substr(sys.dof_names[i].size() - 6) == ".heave")
      f(i) = -sys.mass(i, i) * g;
  const Eigen::VectorXd q = sys.stiffness.ldlt().solve(f);
  ASSERT_TRUE((sys.stiffness * q - f).norm() < 1e-9 * f.norm());
  // Compressive load at contact j = −Σ k·w_upper = −G(:, z_j)ᵀ q.
  ASSERT_EQ(model.contacts().size(), 4u);
  const double front = -(sys.input.col(0) + sys.input.col(1)).dot(q) / g;
  const double rear = -(sys.input.col(2) + sys.input.col(3)).dot(q) / g;
  EXPECT_NEAR(front + rear, 6900.0, 1e-6);
  EXPECT_NEAR(front, 2500.0, 0.02 * 2500.0);  // study app. 2.1 full-load axle loads
  EXPECT_NEAR(rear, 4400.0, 0.02 * 4400.0);
  // The model's own static solution agrees, and a symmetric vehicle loads left = right.
  ASSERT_EQ(model.static_axle_loads().size(), 2u);
  EXPECT_NEAR(model.static_axle_loads()[0].computed_kg, front, 1e-6);
  EXPECT_NEAR(model.static_contact_loads_n()(0), model.static_contact_loads_n()(1), 1e-6);
  // Rear duals: two tyres per side at 0.65 MN/m, about 1.7 cm static tyre deflection.
  const double rear_axle_sink = 4400.0 * g / (4 * 650000.0);  // 1.66 cm
  EXPECT_EQ(sys.dof_names[5], "rear_axle.heave");
  EXPECT_NEAR(model.static_deflection()(5), -rear_axle_sink, 0.02 * rear_axle_sink);
}

TEST(County29, HasNoPlausibilityWarnings) {
  const auto model = vehicle_model::load("county29");
  EXPECT_TRUE(model.warnings().empty()) << model.warnings().front();
}

TEST(SourceAppendix, LoadsVerbatimWithNineDofs) {
  const auto model = vehicle_model::load("source-appendix");
  const auto& sys = model.system();
  ASSERT_EQ(sys.dofs(), 9);
  EXPECT_DOUBLE_EQ(sys.mass(1, 1), 58734.0);  // pitch uses Iy
  EXPECT_DOUBLE_EQ(sys.mass(2, 2), 7876.0);   // roll uses Ix
  EXPECT_DOUBLE_EQ(sys.mass(0, 0), 6900.0);
  // Seat DOF: K entry of seat heave is Kp, coupling with the body −Kp, with pitch Kp·Spx.
  const int zp = 7;
  EXPECT_EQ(sys.dof_names[zp], "seat_front_passenger.heave");
  EXPECT_DOUBLE_EQ(sys.stiffness(zp, zp), 500.0);
  EXPECT_DOUBLE_EQ(sys.stiffness(zp, 0), -500.0);
  EXPECT_DOUBLE_EQ(sys.stiffness(zp, 1), 500.0 * 2.0);
  EXPECT_DOUBLE_EQ(sys.stiffness(zp, 2), -500.0 * 0.05);
  EXPECT_DOUBLE_EQ(sys.damping(8, 8), 100.0);
}

TEST(SourceAppendix, WarningsListEveryImplausibleValue) {
  const auto model = vehicle_model::load("source-appendix");
  EXPECT_TRUE(any_warning_contains(model, "below 0.2 Hz"));
  EXPECT_TRUE(any_warning_contains(model, "tyre stiffness 150 N/m"));
  EXPECT_TRUE(any_warning_contains(model, "equals the gross mass"));
  EXPECT_TRUE(any_warning_contains(model, "axle 'front'"));
  EXPECT_TRUE(any_warning_contains(model, "axle 'rear'"));
  EXPECT_TRUE(any_warning_contains(model, "total body mass 9221"));
  EXPECT_TRUE(any_warning_contains(model, "mirror images but differ"));
  // The lowest mode is near 0.03 Hz, as docs/models.md says of the study's tyres.
  EXPECT_LT(model.modes().front().mode.undamped_frequency_hz, 0.05);
}

TEST(SeatLayout, County29HasAllSeatsOnTheFloorWithTheSurveyedOnes) {
  const auto model = vehicle_model::load("county29");
  const auto seats = load_seat_layout("county29", model);
  ASSERT_EQ(seats.size(), 29u);  // driver + 28 passengers
  std::set<std::string> ids;
  for (const auto& s : seats) ids.insert(s.id);
  EXPECT_EQ(ids.size(), 29u);
  EXPECT_TRUE(ids.count("driver"));
  auto find = [&](const std::string& id) {
    return *std::find_if(seats.begin(), seats.end(), [&](const auto& s) { return s.id == id; });
  };
  EXPECT_DOUBLE_EQ(find("front_passenger").x_m, 2.0);
  EXPECT_DOUBLE_EQ(find("front_passenger").y_m, 0.05);
  EXPECT_DOUBLE_EQ(find("row3").x_m, 1.1);
  EXPECT_DOUBLE_EQ(find("row3").y_m, 0.2);
  EXPECT_NE(find("row3").where.find("county29.textproto:"), std::string::npos);
}

}  // namespace
}  // namespace busride::vehicle
