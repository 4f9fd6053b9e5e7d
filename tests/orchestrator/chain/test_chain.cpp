// The in-process chain road → vehicle → occupant, checked against the analytic frequency
// response built from the models' own M, C, K (not against earlier output of the code).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "busride/common/error.hpp"
#include "busride/chain/chain.hpp"

namespace {

using busride::common::scenario;
using cd = std::complex<double>;
constexpr double pi = std::numbers::pi;

scenario base_scenario() {
  scenario s;
  s.id = "test";
  s.vehicle = "county29";
  s.seat_layout = "county29";
  s.occupant = "source-4dof";
  s.seats = {"front_passenger", "row3"};
  s.speed_kmh = 36.0;
  s.step_ns = 1'000'000;
  s.duration_ns = 4 * busride::common::ns_per_second;
  return s;
}

// Least-squares amplitude of a sinusoid of known frequency over the samples [first, end).
double fitted_amplitude(const std::vector<double>& y, double f_hz, double dt, std::size_t first) {
  double ss = 0, sc = 0, cc = 0, ys = 0, yc = 0, s1 = 0, c1 = 0, y1 = 0;
  const double n = static_cast<double>(y.size() - first);
  for (std::size_t i = first; i < y.size(); ++i) {
    const double t = static_cast<double>(i) * dt;
    const double s = std::sin(2 * pi * f_hz * t), c = std::cos(2 * pi * f_hz * t);
    ss += s * s, sc += s * c, cc += c * c, ys += y[i] * s, yc += y[i] * c;
    s1 += s, c1 += c, y1 += y[i];
  }
  // Normal equations for y ≈ a·sin + b·cos + m.
  Eigen::Matrix3d a;
  a << ss, sc, s1, sc, cc, c1, s1, c1, n;
  const Eigen::Vector3d x = a.ldlt().solve(Eigen::Vector3d(ys, yc, y1));
  return std::hypot(x(0), x(1));
}

// Analytic steady-state head and floor acceleration amplitudes at a seat for road waviness
// A·sin(2π s/λ) on both tracks: vehicle receptance from its M, C, K, then the occupant's
// absolute-coordinate receptance driven by the floor's complex motion.
struct analytic_amplitudes {
  double floor_acc;
  double head_acc;
};
analytic_amplitudes analytic(const busride::orchestration::chain_models& m, int seat, double amp,
                             double wavelength, double speed) {
  const double omega = 2 * pi * speed / wavelength;
  const auto& contacts = m.vehicle.contacts();
  const Eigen::Index nc = static_cast<Eigen::Index>(contacts.size());
  Eigen::VectorXcd u(2 * nc);
  for (Eigen::Index c = 0; c < nc; ++c) {
    // Contact at road coordinate s = v t + x_c sees z = A sin(ω t + 2π x_c/λ).
    const cd z = amp * std::exp(cd(0, 2 * pi * contacts[c].x_m / wavelength));
    u(c) = z;
    u(nc + c) = cd(0, omega) * z;
  }
  const Eigen::VectorXcd q = m.vehicle.frequency_response(omega) * u;
  const auto& mount = m.mounts[static_cast<std::size_t>(seat)];
  const Eigen::VectorXd g = m.vehicle.floor_point_gradient(mount.x_m, mount.y_m);
  const cd z_floor = g.cast<cd>().dot(q);  // g real: dot = gᵀ q
  const auto& occ = m.occupant->absolute_system();
  const Eigen::VectorXcd floor_u =
      (Eigen::VectorXcd(2) << z_floor, cd(0, omega) * z_floor).finished();
  const Eigen::VectorXcd q_occ = busride::linear::frequency_response(occ, omega) * floor_u;
  const int head = busride::occupant::point_index(*m.occupant, "head");
  return {std::abs(omega * omega * z_floor), std::abs(omega * omega * q_occ(head))};
}

TEST(chain, steady_sine_response_matches_frequency_response_of_vehicle_and_occupant) {
  const double speed = 10.0, amp = 0.005;
  for (double f : {0.5, 1.5, 3.0, 6.0, 12.0, 20.0}) {
    SCOPED_TRACE("f = " + std::to_string(f) + " Hz");
    scenario s = base_scenario();
    s.speed_kmh = speed * 3.6;
    s.duration_ns = 14 * busride::common::ns_per_second;
    auto* sine = s.road.mutable_sine();
    sine->set_amplitude_m(amp);
    sine->set_wavelength_m(speed / f);
    s.road.set_tracks(busride::config::COHERENT);
    const auto series = busride::orchestration::run_in_process(s);
    const auto models = busride::orchestration::load_chain_models(s);
    const double dt = 1e-3;
    // Fit over the last whole number of periods of at least 4 s (transients have decayed).
    const std::size_t window = static_cast<std::size_t>(std::ceil(4.0 * f) / f / dt);
    const std::size_t first = series.rows() - window;
    for (int seat = 0; seat < 2; ++seat) {
      const auto expected = analytic(models, seat, amp, speed / f, speed);
      const std::string id = s.seats[static_cast<std::size_t>(seat)];
      const double floor = fitted_amplitude(series.column(id + ".floor.acc_z"), f, dt, first);
      const double head = fitted_amplitude(series.column(id + ".head.acc_z"), f, dt, first);
      EXPECT_NEAR(floor / expected.floor_acc, 1.0, 0.005) << id << " floor";
      EXPECT_NEAR(head / expected.head_acc, 1.0, 0.005) << id << " head";
    }
  }
}

TEST(chain, cvode_and_exact_discretisation_agree_on_a_sine_bump_run) {
  scenario s = base_scenario();
  auto* bump = s.road.mutable_sine_bump();
  bump->set_height_m(0.06);
  bump->set_length_m(0.5);
  bump->set_lead_in_m(2.0);
  s.method = busride::linear::integrator::exact;
  const auto exact = busride::orchestration::run_in_process(s);
  s.method = busride::linear::integrator::cvode;
  const auto cvode = busride::orchestration::run_in_process(s);
  ASSERT_EQ(exact.names, cvode.names);
  ASSERT_EQ(exact.rows(), cvode.rows());
  for (std::size_t c = 0; c < exact.columns(); ++c) {
    double peak = 0, worst = 0;
    for (std::size_t r = 0; r < exact.rows(); ++r) {
      peak = std::max(peak, std::abs(exact.at(r, c)));
      worst = std::max(worst, std::abs(exact.at(r, c) - cvode.at(r, c)));
    }
    // A bump across both tracks rolls nothing: the lateral floor stays exactly 0 in both.
    if (peak == 0.0 && exact.names[c].ends_with(".floor.acc_y")) continue;
    ASSERT_GT(peak, 0.0) << exact.names[c] << " never moved: the bump was not met";
    EXPECT_LT(worst / peak, 1e-6) << exact.names[c];
  }
}

TEST(chain, one_way_run_is_repeatable_bit_for_bit) {
  scenario s = base_scenario();
  s.duration_ns = busride::common::ns_per_second;
  s.road.mutable_iso8608()->set_road_class("C");
  const auto a = busride::orchestration::run_in_process(s);
  const auto b = busride::orchestration::run_in_process(s);
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.rows(), static_cast<std::size_t>(s.steps() + 1));
  EXPECT_EQ(a.time.back(), s.duration_ns);
}

TEST(chain, unknown_seat_is_rejected_with_its_name) {
  scenario s = base_scenario();
  s.road.mutable_iso8608()->set_road_class("C");
  s.seats = {"row3", "no_such_seat"};
  try {
    busride::orchestration::run_in_process(s);
    FAIL() << "no error for an unknown seat";
  } catch (const busride::common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_seat"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("seats"), std::string::npos) << e.what();
  }
}

}  // namespace
