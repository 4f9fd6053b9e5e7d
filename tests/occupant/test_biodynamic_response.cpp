// Biodynamic response (apparent mass, impedance, STHT) checked against first principles: the
// static limits, an assembly of each model file's links written here (not the library's), the
// absolute-coordinate formulation, the power balance, and the closed form of a 1-DOF model.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <string>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/occupant/biodynamic_response.hpp"
#include "busride/occupant/lumped_model.hpp"
#include "busride/occupant/occupant_model.hpp"
#include "occupant.pb.h"

namespace busride::occupant {
namespace {

using cd = std::complex<double>;
constexpr double two_pi = 2.0 * std::numbers::pi;

config::lumped_occupant_model read_spec(const std::string& name) {
  config::lumped_occupant_model spec;
  common::load_config(std::string(BUSRIDE_CONFIG_DIR) + "/occupants/" + name + ".textproto", spec);
  return spec;
}

double file_total_mass(const config::lumped_occupant_model& spec) {
  double total = spec.rigid_mass_kg();
  for (const auto& m : spec.masses()) total += m.mass_kg();
  return total;
}

// The model driven at its floor (the seat surface of a rigid seat, or the floor under the seat
// mount) with unit velocity amplitude: z = 1/(jω). Every mass's absolute displacement solves
// −ω² m_i q_i + Σ (k + jωc)(q_i − q_other) = 0, assembled here from the file's links.
struct harmonic_solution {
  double omega;
  cd z;                              // floor displacement amplitude
  Eigen::VectorXcd q;                // mass displacement amplitudes, file order
  cd force_on_body;                  // what the floor exerts on the occupant
  double dissipated_w;               // mean power in the dampers
  std::map<std::string, cd> points;  // displacement of every point name (masses and aliases)
};

harmonic_solution solve_from_links(const config::lumped_occupant_model& spec, double f_hz) {
  harmonic_solution s;
  s.omega = two_pi * f_hz;
  const cd jw(0.0, s.omega);
  s.z = 1.0 / jw;
  const int n = spec.masses_size();
  std::map<std::string, int> index;
  for (int i = 0; i < n; ++i) index[spec.masses(i).name()] = i;
  Eigen::MatrixXcd a = Eigen::MatrixXcd::Zero(n, n);
  Eigen::VectorXcd b = Eigen::VectorXcd::Zero(n);
  for (int i = 0; i < n; ++i) a(i, i) -= s.omega * s.omega * spec.masses(i).mass_kg();
  for (const auto& link : spec.links()) {
    const cd kappa = link.stiffness_n_per_m() + jw * link.damping_n_s_per_m();
    const int i = index.at(link.mass());
    a(i, i) += kappa;
    if (link.parent() == "floor") {
      b(i) += kappa * s.z;
    } else {
      const int j = index.at(link.parent());
      a(j, j) += kappa;
      a(i, j) -= kappa;
      a(j, i) -= kappa;
    }
  }
  s.q = a.fullPivLu().solve(b);
  const cd floor_acc = jw * jw * s.z;
  s.force_on_body = spec.rigid_mass_kg() * floor_acc;
  s.dissipated_w = 0.0;
  for (const auto& link : spec.links()) {
    const cd qi = s.q(index.at(link.mass()));
    const cd qj = link.parent() == "floor" ? s.z : s.q(index.at(link.parent()));
    if (link.parent() == "floor")
      s.force_on_body += (link.stiffness_n_per_m() + jw * link.damping_n_s_per_m()) * (s.z - qi);
    s.dissipated_w += 0.5 * link.damping_n_s_per_m() * std::norm(jw * (qi - qj));
  }
  for (int i = 0; i < n; ++i) {
    s.points[spec.masses(i).name()] = s.q(i);
    for (const auto& alias : spec.masses(i).aliases()) s.points[alias] = s.q(i);
  }
  return s;
}

const std::vector<std::string>& shipped_models() {
  static const auto names = available_occupant_models();
  return names;
}

TEST(BiodynamicResponse, ShipsTheLiteratureModels) {
  for (const char* name : {"boileau-rakheja-1998", "wan-schimmels-1995", "fairley-griffin-1989",
                           "source-4dof", "rigid-passenger"})
    EXPECT_NE(std::find(shipped_models().begin(), shipped_models().end(), name),
              shipped_models().end())
        << name;
}

// As f → 0 the body moves with its support: the apparent mass is every mass of the file and
// the head moves with the seat.
TEST(BiodynamicResponse, LowFrequencyLimitIsTheTotalMassAndUnitTransmissibility) {
  for (const auto& name : shipped_models()) {
    SCOPED_TRACE(name);
    const auto model = load_occupant_model(name);
    const double total = file_total_mass(read_spec(name));
    const auto r = compute_biodynamic_response(*model, {1e-3});
    EXPECT_NEAR(r.total_mass_kg, total, 1e-9 * total);
    EXPECT_NEAR(std::abs(r.apparent_mass_kg[0]), total, 1e-6 * total);
    EXPECT_NEAR(std::arg(r.apparent_mass_kg[0]), 0.0, 1e-4);
    EXPECT_NEAR(std::abs(r.stht[0] - 1.0), 0.0, 1e-6);
  }
}

// The library works in relative coordinates (floor acceleration in); the file's links assembled
// here in absolute coordinates (floor velocity in) must give the same force, hence the same
// apparent mass, impedance and STHT.
TEST(BiodynamicResponse, MatchesAnAssemblyOfTheFileLinks) {
  for (const auto& name : shipped_models()) {
    SCOPED_TRACE(name);
    const auto spec = read_spec(name);
    const auto model = load_occupant_model(name);
    const std::vector<double> freqs{0.5, 1.7, 4.0, 5.3, 8.0, 12.5, 20.0};
    const auto r = compute_biodynamic_response(*model, freqs);
    for (std::size_t i = 0; i < freqs.size(); ++i) {
      SCOPED_TRACE(freqs[i]);
      const auto s = solve_from_links(spec, freqs[i]);
      const cd jw(0.0, s.omega);
      const cd floor_acc = jw * jw * s.z;
      const cd am = s.force_on_body / floor_acc;
      EXPECT_LT(std::abs(r.apparent_mass_kg[i] - am), 1e-9 * std::abs(am));
      const cd z = s.force_on_body / (jw * s.z);  // force per unit floor velocity
      EXPECT_LT(std::abs(r.impedance_n_s_per_m[i] - z), 1e-9 * std::abs(z));
      const bool has_seat = s.points.count("seat") > 0;
      const cd stht = s.points.at("head") / (has_seat ? s.points.at("seat") : s.z);
      EXPECT_LT(std::abs(r.stht[i] - stht), 1e-9 * std::abs(stht));
      EXPECT_EQ(r.stht_base, has_seat ? "seat" : "floor");
    }
  }
}

// Impedance = jω · apparent mass, with the impedance taken from the other formulation of the
// interface: the absolute system driven by floor displacement and velocity.
TEST(BiodynamicResponse, ImpedanceIsJOmegaTimesApparentMass) {
  for (const auto& name : shipped_models()) {
    if (read_spec(name).rigid_mass_kg() > 0.0) continue;  // no absolute read-out (see below)
    SCOPED_TRACE(name);
    const auto model = load_occupant_model(name);
    const auto& sys = model->absolute_system();
    const auto& out = model->absolute_outputs();
    const int force = static_cast<int>(out.names.size()) - 1;
    ASSERT_EQ(out.names[force], "seat_force");
    for (double f : {0.5, 3.0, 4.6, 9.0, 20.0}) {
      const double w = two_pi * f;
      const cd jw(0.0, w);
      const cd z_floor = 1.0 / jw;  // unit floor velocity
      Eigen::VectorXcd u(2);
      u << z_floor, 1.0;
      Eigen::MatrixXcd h = linear::frequency_response(sys, w);
      const Eigen::VectorXcd q = h * u;
      Eigen::VectorXcd x(2 * sys.dofs());
      x << q, jw * q;
      const cd on_floor =
          (out.c.row(force).cast<cd>() * x)(0) + (out.d.row(force).cast<cd>() * u)(0);
      const cd impedance = -on_floor;  // per unit floor velocity
      const auto r = compute_biodynamic_response(*model, {f});
      EXPECT_LT(std::abs(r.impedance_n_s_per_m[0] - impedance), 1e-9 * std::abs(impedance)) << f;
      EXPECT_LT(std::abs(r.impedance_n_s_per_m[0] - jw * r.apparent_mass_kg[0]),
                1e-12 * std::abs(impedance));
    }
  }
}

// Mean power the seat puts into the occupant, ½·Re(F·v̄), equals the mean power the dampers of
// the file dissipate, ½·Σ c·|Δv|² (springs and masses store and return energy over a cycle).
TEST(BiodynamicResponse, MeanInputPowerEqualsDamperDissipation) {
  for (const auto& name : shipped_models()) {
    SCOPED_TRACE(name);
    const auto spec = read_spec(name);
    const auto model = load_occupant_model(name);
    for (double f : {0.5, 2.0, 4.8, 7.5, 15.0, 20.0}) {
      const auto r = compute_biodynamic_response(*model, {f});
      const double input_w = 0.5 * r.impedance_n_s_per_m[0].real();  // |v| = 1 m/s
      const double dissipated_w = solve_from_links(spec, f).dissipated_w;
      EXPECT_GT(dissipated_w, 0.0);
      EXPECT_NEAR(input_w, dissipated_w, 1e-9 * dissipated_w) << f;
    }
  }
}

// Fairley & Griffin: M(ω) = m0 + m1·(k + jωc)/(k − ω²m1 + jωc), the body's 1-DOF closed form,
// with its resonance at √(k/m1) = 31.4 rad/s and damping ratio 0.475 (the file's source).
TEST(BiodynamicResponse, FairleyGriffinMatchesTheOneDofClosedForm) {
  const auto spec = read_spec("fairley-griffin-1989");
  const double m0 = spec.rigid_mass_kg(), m1 = spec.masses(0).mass_kg();
  const double k = spec.links(0).stiffness_n_per_m(), c = spec.links(0).damping_n_s_per_m();
  const auto model = load_occupant_model("fairley-griffin-1989");
  const auto modes = linear::modal_analysis(model->relative_system());
  ASSERT_EQ(modes.size(), 1u);
  EXPECT_NEAR(modes[0].undamped_frequency_hz * two_pi, 31.4, 1e-9);
  EXPECT_NEAR(modes[0].damping_ratio, 0.475, 1e-9);
  const std::vector<double> freqs{0.5, 2.0, 5.0, 10.0, 20.0};
  const auto r = compute_biodynamic_response(*model, freqs);
  for (std::size_t i = 0; i < freqs.size(); ++i) {
    const double w = two_pi * freqs[i];
    const cd body = (k + cd(0, w * c)) / (k - w * w * m1 + cd(0, w * c));
    EXPECT_LT(std::abs(r.apparent_mass_kg[i] - (m0 + m1 * body)), 1e-10 * (m0 + m1));
    EXPECT_LT(std::abs(r.stht[i] - body), 1e-12);
  }
  // A model carrying a rigid mass cannot give its seat force from floor displacement alone.
  EXPECT_THROW(model->absolute_outputs(), common::input_error);
}

// Wan & Schimmels' spine link runs beside the viscera: the upper and lower torso each carry two
// links, and the stiffness matrix holds the parallel term.
TEST(BiodynamicResponse, WanSchimmelsParallelLinkIsInTheStiffness) {
  const auto spec = read_spec("wan-schimmels-1995");
  const auto model = load_occupant_model("wan-schimmels-1995");
  const auto& k_matrix = model->absolute_system().stiffness;
  // File order: head, upper_torso, viscera, lower_torso; links k1..k5 in file order.
  std::vector<double> k;
  for (const auto& link : spec.links()) k.push_back(link.stiffness_n_per_m());
  ASSERT_EQ(k.size(), 5u);
  Eigen::Matrix4d expected;
  expected << k[0], -k[0], 0, 0,                //
      -k[0], k[0] + k[1] + k[4], -k[1], -k[4],  //
      0, -k[1], k[1] + k[2], -k[2],             //
      0, -k[4], -k[2], k[2] + k[3] + k[4];
  EXPECT_LT((k_matrix - expected).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Iso5982, IdealizedMeanStartsAtOneAndPeaksNearFiveHertz) {
  EXPECT_NEAR(std::abs(iso5982_stht_mean(1e-6)), 1.0, 1e-3);  // K·ΠB/ΠD = 1.0002
  // The standard's Table 3 values as the coefficients' source quotes them (to ±0.05).
  EXPECT_NEAR(std::abs(iso5982_stht_mean(4.0)), 1.45, 0.05);
  EXPECT_NEAR(std::abs(iso5982_stht_mean(5.0)), 1.47, 0.05);
  EXPECT_LT(std::abs(iso5982_stht_mean(20.0)), 0.5);
}

TEST(Iso5982, DistanceIsTheRmsDifferenceInsideTheBand) {
  biodynamic_response r;
  for (double f : {0.25, 0.5, 5.0, 20.0, 25.0}) {
    r.frequency_hz.push_back(f);
    // 0.1 away from the mean inside the band; far away outside, where it must not count.
    r.stht.push_back(f < 0.5 || f > 20.0 ? cd(100.0) : iso5982_stht_mean(f) + cd(0.0, 0.1));
  }
  const auto d = iso5982_stht_distance(r);
  EXPECT_EQ(d.points, 3);
  EXPECT_NEAR(d.complex_rms, 0.1, 1e-12);
  biodynamic_response outside;
  outside.frequency_hz = {30.0};
  outside.stht = {cd(1.0)};
  EXPECT_TRUE(std::isnan(iso5982_stht_distance(outside).complex_rms));
}

TEST(FrequencyGrid, IncludesBothEndsAndNamesBadOptions) {
  const auto grid = frequency_grid(0.5, 20.0, 0.1);
  ASSERT_EQ(grid.size(), 196u);
  EXPECT_DOUBLE_EQ(grid.front(), 0.5);
  EXPECT_NEAR(grid.back(), 20.0, 1e-12);
  auto expect_error = [](double lo, double hi, double step, const std::string& option) {
    try {
      frequency_grid(lo, hi, step);
      FAIL() << option;
    } catch (const common::input_error& e) {
      EXPECT_NE(std::string(e.what()).find(option), std::string::npos) << e.what();
    }
  };
  expect_error(0.0, 20.0, 0.1, "--f-min-hz");
  expect_error(5.0, 1.0, 0.1, "--f-max-hz");
  expect_error(0.5, 20.0, 0.0, "--step-hz");
  expect_error(0.5, 20.0, NAN, "--step-hz");
  expect_error(0.5, 2e4, 1e-4, "--step-hz");
}

TEST(PhaseUnwrap, FollowsThePhaseAcrossMinus180) {
  const std::vector<cd> v{std::polar(1.0, -170.0 * std::numbers::pi / 180.0),
                          std::polar(1.0, 175.0 * std::numbers::pi / 180.0)};
  const auto p = unwrapped_phase_deg(v);
  EXPECT_NEAR(p[0], -170.0, 1e-9);
  EXPECT_NEAR(p[1], -185.0, 1e-9);
}

// Writes `text` to a temp file and expects loading to fail with `field` at `line`.
void expect_rejected(const std::string& text, const std::string& field, int line) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("busride-biodyn-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path =
      dir /
      (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".textproto");
  std::ofstream(path) << text;
  try {
    load_occupant_model(path.string());
    ADD_FAILURE() << "accepted a bad model: " << field;
  } catch (const common::input_error& e) {
    const std::string what = e.what();
    const std::string where = path.string() + ":" + std::to_string(line) + ":";
    EXPECT_EQ(what.rfind(where, 0), 0u) << what << "\nexpected to start with " << where;
    EXPECT_NE(what.find(field), std::string::npos) << what << "\nexpected field " << field;
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

TEST(RigidSeatModel, SeatMassOnARigidSeatIsRefused) {
  expect_rejected(
      "rigid_seat: true\n"
      "masses { name: \"pelvis\" mass_kg: 40 }\n"  // 2
      "masses { name: \"seat\" mass_kg: 15 }\n"    // 3
      "links { mass: \"pelvis\" parent: \"seat\" stiffness_n_per_m: 4e4 }\n"
      "links { mass: \"seat\" parent: \"floor\" stiffness_n_per_m: 7e3 }\n",
      "masses[1].name", 3);
}

TEST(RigidSeatModel, RigidMassNeedsARigidSeat) {
  expect_rejected(
      "masses { name: \"seat\" mass_kg: 15 }\n"
      "links { mass: \"seat\" parent: \"floor\" stiffness_n_per_m: 7e3 }\n"
      "rigid_mass_kg: 6\n",  // 3
      "rigid_mass_kg", 3);
}

TEST(RigidSeatModel, NegativeRigidMassIsRefused) {
  expect_rejected(
      "rigid_seat: true\n"
      "rigid_mass_kg: -1\n"  // 2
      "masses { name: \"head\" mass_kg: 40 }\n"
      "links { mass: \"head\" parent: \"floor\" stiffness_n_per_m: 4e4 }\n",
      "rigid_mass_kg", 2);
}

TEST(RigidSeatModel, ModelWithoutHeadHasNoTransmissibility) {
  const auto model = load_occupant_model("rigid-passenger");  // has a head alias: accepted
  EXPECT_NO_THROW(compute_biodynamic_response(*model, {1.0}));
  config::lumped_occupant_model spec;
  auto* m = spec.add_masses();
  m->set_name("pelvis");
  m->set_mass_kg(40);
  auto* l = spec.add_links();
  l->set_mass("pelvis");
  l->set_parent("floor");
  l->set_stiffness_n_per_m(4e4);
  spec.set_rigid_seat(true);
  const lumped_model headless(spec, "headless.textproto");
  try {
    compute_biodynamic_response(headless, {1.0});
    FAIL();
  } catch (const common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("'head'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("headless"), std::string::npos) << e.what();
  }
}

TEST(RigidSeatModel, FmuIsRefusedClearly) {
  try {
    load_occupant_model("passenger.fmu");
    FAIL();
  } catch (const common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("FMU"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace busride::occupant

namespace busride::occupant {
namespace {

// A seat of mass m on a spring k and a damper c: T = (k + jωc)/(k − mω² + jωc), whose peak is at
// ω_p = ω_n √(√(1 + 8ζ²) − 1) / (2ζ) (the base-excited oscillator's closed form).
TEST(SeatTransmissibility, PeakOfOneDofSeatIsTheClosedForm) {
  const double m = 50, k = 20000, c = 400;
  config::lumped_occupant_model spec;
  auto* mass = spec.add_masses();
  mass->set_name("seat");
  mass->set_mass_kg(m);
  auto* link = spec.add_links();
  link->set_mass("seat");
  link->set_parent("floor");
  link->set_stiffness_n_per_m(k);
  link->set_damping_n_s_per_m(c);
  const lumped_model model(spec, "one-dof-seat");
  const double wn = std::sqrt(k / m), zeta = c / (2 * std::sqrt(k * m));
  const double wp = wn * std::sqrt(std::sqrt(1 + 8 * zeta * zeta) - 1) / (2 * zeta);
  const std::complex<double> jw(0, wp);
  const double peak = std::abs((k + jw * c) / (k - m * wp * wp + jw * c));
  const auto found = seat_transmissibility_peak(model);
  ASSERT_TRUE(found.has_value());
  EXPECT_NEAR(found->frequency_hz, wp / (2 * std::numbers::pi), 1e-5);
  EXPECT_NEAR(found->magnitude, peak, 1e-9 * peak);
  // A body on a rigid seat has no seat of its own.
  EXPECT_FALSE(seat_transmissibility_peak(*load_occupant_model("boileau-rakheja-1998")));
}

}  // namespace
}  // namespace busride::occupant
