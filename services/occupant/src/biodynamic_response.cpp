#include "busride/occupant/biodynamic_response.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "busride/common/error.hpp"
#include "busride/linear/linear_system.hpp"

namespace busride::occupant {
namespace {

int output_row(const linear::output_map& out, const std::string& name) {
  const auto found = std::find(out.names.begin(), out.names.end(), name);
  return found == out.names.end() ? -1 : static_cast<int>(found - out.names.begin());
}

// Read-outs y = C x + D u for the harmonic state x = [q; jω q] of unit floor acceleration.
Eigen::VectorXcd harmonic_outputs(const linear::second_order_system& sys,
                                  const linear::output_map& out, double omega) {
  const Eigen::VectorXcd q = linear::frequency_response(sys, omega).col(0);
  const int n = sys.dofs();
  Eigen::VectorXcd x(2 * n);
  x.head(n) = q;
  x.tail(n) = std::complex<double>(0.0, omega) * q;
  return out.c.cast<std::complex<double>>() * x + out.d.col(0).cast<std::complex<double>>();
}

}  // namespace

std::vector<std::complex<double>> simulated_phasors(const occupant_model& model,
                                                    double frequency_hz) {
  const double f = frequency_hz;
  if (!std::isfinite(f) || !(f > 0.0))
    throw std::invalid_argument(fmt::format("frequency must be finite and > 0, got {}", f));
  // N samples per period, h ≤ 1 ms, h a whole number of ns: the input runs at 1 / (N h), within
  // 1e-7 of f, so that every window holds whole periods.
  const auto samples = static_cast<std::int64_t>(std::max(200.0, std::ceil(1000.0 / f)));
  const auto h_ns = static_cast<common::time_ns>(std::llround(1e9 / (f * samples)));
  const double h = common::to_seconds(h_ns);
  const double omega = 2.0 * std::numbers::pi / (samples * h);
  auto seat = model.make_seat(linear::integrator::exact, h_ns, input_mode::floor_acceleration);
  auto floor_at = [&](std::int64_t k) { return floor_motion{0.0, 0.0, std::cos(omega * k * h)}; };
  const std::size_t outputs = model.point_names().size() + 1;
  // The floor input is held first-order between samples: the fundamental of a linearly
  // interpolated cosine is sinc²(ωh/2) of it, divided out.
  const double half = 0.5 * omega * h;
  const double hold_gain = std::pow(std::sin(half) / half, 2);
  std::int64_t k = 0;
  seat->initial(floor_at(0));
  auto window = [&] {  // two periods, phasors by a discrete Fourier sum
    std::vector<std::complex<double>> sum(outputs);
    const std::int64_t n = 2 * samples;
    for (std::int64_t i = 0; i < n; ++i, ++k) {
      const auto r = seat->advance(floor_at(k), floor_at(k + 1));
      const std::complex<double> e = std::polar(2.0 / n, -omega * (k + 1) * h);
      for (std::size_t j = 0; j + 1 < outputs; ++j) sum[j] += r.acc_mps2[j] * e;
      sum[outputs - 1] += r.seat_force_n * e;
    }
    for (auto& s : sum) s /= hold_gain;
    return sum;
  };
  // Settle at least 8 periods and 4 s (slow modes), then until two windows agree.
  const auto settle_steps = std::max<std::int64_t>(8 * samples, std::llround(4.0 / h));
  while (k < settle_steps) seat->advance(floor_at(k), floor_at(k + 1)), ++k;
  auto previous = window();
  for (;;) {
    auto current = window();
    double change = 0.0, scale = 1e-12;
    for (std::size_t j = 0; j < outputs; ++j) {
      change = std::max(change, std::abs(current[j] - previous[j]));
      scale = std::max(scale, std::abs(current[j]));
    }
    if (change <= 1e-6 * scale) return current;
    if (k * h > 120.0)
      throw std::runtime_error(
          fmt::format("occupant model '{}': its response to {} Hz has not settled after 120 s",
                      model.name(), f));
    previous = std::move(current);
  }
}

std::vector<double> frequency_grid(double f_min_hz, double f_max_hz, double step_hz) {
  auto bad = [](const char* option, double value, const char* rule) {
    throw common::input_error(option, fmt::format("must be {}, got {}", rule, value));
  };
  if (!std::isfinite(f_min_hz) || !(f_min_hz > 0.0)) bad("--f-min-hz", f_min_hz, "finite and > 0");
  if (!std::isfinite(f_max_hz) || f_max_hz < f_min_hz)
    bad("--f-max-hz", f_max_hz, "finite and >= --f-min-hz");
  if (!std::isfinite(step_hz) || !(step_hz > 0.0)) bad("--step-hz", step_hz, "finite and > 0");
  const double count = std::floor((f_max_hz - f_min_hz) / step_hz + 1e-3) + 1.0;
  if (count > 100000.0) bad("--step-hz", step_hz, "coarse enough for at most 100000 frequencies");
  std::vector<double> grid;
  // f_min + i·step, not a running sum, so that no rounding accumulates along the grid.
  for (int i = 0; i < static_cast<int>(count); ++i) grid.push_back(f_min_hz + i * step_hz);
  return grid;
}

namespace {

// The same response, measured by simulating a model without matrices (an FMU).
biodynamic_response simulated_response(const occupant_model& model,
                                       const std::vector<double>& frequency_hz) {
  const std::string where = "occupant model '" + model.name() + "'";
  const auto& points = model.point_names();
  const auto find = [&](const char* p) {
    const auto it = std::find(points.begin(), points.end(), p);
    return it == points.end() ? -1 : static_cast<int>(it - points.begin());
  };
  const int head = find("head"), seat = find("seat");
  const int force = static_cast<int>(points.size());
  if (head < 0)
    throw common::input_error(where,
                              "has no 'head' point: the seat-to-head transmissibility needs one");
  biodynamic_response r;
  r.occupant = model.name();
  r.stht_base = seat >= 0 ? "seat" : "floor";
  r.driving_point =
      (seat >= 0 ? std::string("the floor at the seat mount (the model includes its seat)")
                 : std::string("the floor input of the model")) +
      "; measured by simulating the model (it has no matrices)";
  try {
    r.total_mass_kg = model.translational_mass_kg();
  } catch (const common::input_error&) {  // no declared mass: the quasi-static apparent mass
    r.total_mass_kg = -simulated_phasors(model, 0.05)[static_cast<std::size_t>(force)].real();
  }
  for (double f : frequency_hz) {
    const auto y = simulated_phasors(model, f);
    const double omega = 2.0 * std::numbers::pi * f;
    const std::complex<double> apparent_mass = -y[static_cast<std::size_t>(force)];
    r.frequency_hz.push_back(f);
    r.apparent_mass_kg.push_back(apparent_mass);
    r.impedance_n_s_per_m.push_back(std::complex<double>(0.0, omega) * apparent_mass);
    r.stht.push_back(seat >= 0
                         ? y[static_cast<std::size_t>(head)] / y[static_cast<std::size_t>(seat)]
                         : y[static_cast<std::size_t>(head)]);
    if (seat >= 0) r.seat_transmissibility.push_back(y[static_cast<std::size_t>(seat)]);
  }
  return r;
}

}  // namespace

biodynamic_response compute_biodynamic_response(const occupant_model& model,
                                                const std::vector<double>& frequency_hz) {
  if (!model.has_linear_systems()) return simulated_response(model, frequency_hz);
  // The relative system takes the floor acceleration alone, which is what a shaker prescribes.
  const auto& sys = model.relative_system();
  const auto& out = model.relative_outputs();
  const std::string where = "occupant model '" + model.name() + "'";
  if (sys.inputs() != 1)
    throw common::input_error(where, "its relative system must have one input (z̈_floor)");
  const int head = output_row(out, "head");
  const int force = output_row(out, "seat_force");
  const int seat = output_row(out, "seat");
  if (head < 0)
    throw common::input_error(where,
                              "has no 'head' point: the seat-to-head transmissibility needs one");
  if (force < 0) throw common::input_error(where, "has no 'seat_force' read-out");

  biodynamic_response r;
  r.occupant = model.name();
  r.stht_base = seat >= 0 ? "seat" : "floor";
  r.driving_point =
      seat >= 0 ? "the floor at the seat mount (the model includes its seat; the apparent mass "
                  "includes the seat mass and the STHT is head over the seat point)"
                : "the seat surface of a rigid seat (it moves with the floor; the STHT is head "
                  "over the seat surface)";
  // The seat force is the force ON the floor; the occupant feels its opposite.
  Eigen::VectorXcd rest;
  try {
    rest = harmonic_outputs(sys, out, 0.0);
  } catch (const std::invalid_argument&) {
    throw common::input_error(where, "has no static equilibrium (singular stiffness)");
  }
  r.total_mass_kg = -rest(force).real();
  for (double f : frequency_hz) {
    if (!std::isfinite(f) || !(f > 0.0))
      throw std::invalid_argument(fmt::format("frequency must be finite and > 0, got {}", f));
    const double omega = 2.0 * std::numbers::pi * f;
    const Eigen::VectorXcd y = harmonic_outputs(sys, out, omega);
    const std::complex<double> apparent_mass = -y(force);
    r.frequency_hz.push_back(f);
    r.apparent_mass_kg.push_back(apparent_mass);
    // ż = z̈ / (jω) for harmonic motion, so F / ż = jω · F / z̈.
    r.impedance_n_s_per_m.push_back(std::complex<double>(0.0, omega) * apparent_mass);
    r.stht.push_back(seat >= 0 ? y(head) / y(seat) : y(head));
    if (seat >= 0) r.seat_transmissibility.push_back(y(seat));
  }
  return r;
}

std::optional<response_peak> seat_transmissibility_peak(const occupant_model& model,
                                                        double f_min_hz, double f_max_hz) {
  if (!model.has_linear_systems()) return std::nullopt;
  const auto& out = model.relative_outputs();
  const int seat = output_row(out, "seat");
  if (seat < 0) return std::nullopt;
  const auto& sys = model.relative_system();
  // The seat point's absolute acceleration per unit floor acceleration.
  auto gain = [&](double f) {
    return std::abs(harmonic_outputs(sys, out, 2.0 * std::numbers::pi * f)(seat));
  };
  const auto grid = frequency_grid(f_min_hz, f_max_hz, 0.01);
  std::size_t best = 0;
  double best_gain = -1;
  for (std::size_t i = 0; i < grid.size(); ++i)
    if (const double g = gain(grid[i]); g > best_gain) best = i, best_gain = g;
  // Golden section on the bracket around the best grid point (a single peak there).
  double lo = grid[best > 0 ? best - 1 : best], hi = grid[std::min(best + 1, grid.size() - 1)];
  const double phi = (std::sqrt(5.0) - 1.0) / 2.0;
  while (hi - lo > 1e-6) {
    const double a = hi - phi * (hi - lo), b = lo + phi * (hi - lo);
    if (gain(a) >= gain(b))
      hi = b;
    else
      lo = a;
  }
  const double f = 0.5 * (lo + hi);
  return response_peak{f, gain(f)};
}

std::vector<double> unwrapped_phase_deg(const std::vector<std::complex<double>>& values) {
  std::vector<double> phase;
  for (const auto& v : values) {
    double p = std::arg(v) * 180.0 / std::numbers::pi;
    if (!phase.empty()) p += 360.0 * std::round((phase.back() - p) / 360.0);
    phase.push_back(p);
  }
  return phase;
}

// Table C.1 of ISO 5982:2001 as transcribed by a public vibration-analysis tool (see the source
// string); the DC gain K·ΠB/ΠD = 1.0002 is a check of the transcription (STHT → 1 as f → 0).
namespace {
constexpr double iso_k = 275.0;
constexpr std::array<double, 3> iso_a{13.16, 4.24, 3.62};
constexpr std::array<double, 3> iso_b{149.65, 38.0, 9.83};
constexpr std::array<double, 4> iso_c{28.21, 10.69, 3.67, 3.78};
constexpr std::array<double, 4> iso_d{324.0, 121.0, 30.25, 12.96};
}  // namespace

const char* const iso5982_stht_source =
    "ISO 5982:2001 Annex C Table C.1 (H(s) = K*P(s)/Q(s), s = j*f, f in Hz; K 275; numerator "
    "s^2+A s+B with (A,B) = (13.16,149.65) (4.24,38.0) (3.62,9.83); denominator s^2+C s+D with "
    "(C,D) = (28.21,324) (10.69,121) (3.67,30.25) (3.78,12.96)), read from a secondary source: "
    "a public GitHub vibration-analysis tool's reference-curve module, which states it checked "
    "them against the standard's Table 3 (|H| 1.45 at 4 Hz, 1.47 at 5 Hz, within 0.05 over "
    "0.5-20 Hz). Not checked against the standard itself. Valid per that source for adults "
    "49-93 kg (56-90 kg for the STHT), upright without backrest, 0.5-20 Hz, 1-5 m/s^2 r.m.s.";

std::complex<double> iso5982_stht_mean(double frequency_hz) {
  const std::complex<double> s(0.0, frequency_hz);
  std::complex<double> p = 1.0, q = 1.0;
  for (std::size_t i = 0; i < iso_a.size(); ++i) p *= s * s + iso_a[i] * s + iso_b[i];
  for (std::size_t i = 0; i < iso_c.size(); ++i) q *= s * s + iso_c[i] * s + iso_d[i];
  return iso_k * p / q;
}

stht_distance iso5982_stht_distance(const biodynamic_response& response) {
  stht_distance d;
  double sum_complex = 0.0, sum_magnitude = 0.0;
  for (std::size_t i = 0; i < response.frequency_hz.size(); ++i) {
    const double f = response.frequency_hz[i];
    if (f < iso5982_min_hz || f > iso5982_max_hz) continue;
    const std::complex<double> iso = iso5982_stht_mean(f);
    sum_complex += std::norm(response.stht[i] - iso);
    sum_magnitude += std::pow(std::abs(response.stht[i]) - std::abs(iso), 2);
    ++d.points;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  d.complex_rms = d.points ? std::sqrt(sum_complex / d.points) : nan;
  d.magnitude_rms = d.points ? std::sqrt(sum_magnitude / d.points) : nan;
  return d;
}

response_peak magnitude_peak(const std::vector<double>& frequency_hz,
                             const std::vector<std::complex<double>>& values) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  response_peak peak{nan, nan};
  for (std::size_t i = 0; i < values.size() && i < frequency_hz.size(); ++i)
    if (!(std::abs(values[i]) <= peak.magnitude)) peak = {frequency_hz[i], std::abs(values[i])};
  return peak;
}

}  // namespace busride::occupant
