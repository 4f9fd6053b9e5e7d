#pragma once
// ISO 2631-5:2004, Annex A: the lumbar spine's response to repeated shocks at the seat surface
// and the doses built from it (docs/models.md#iso-2631-5-spinal-dose).
//
//  - The seat-surface acceleration is resampled to 160 Hz (Annex A: the models are defined at
//    that rate): a 4th-order Butterworth low-pass at 75 Hz, then linear interpolation.
//  - x and y: a single-degree-of-freedom model of the spine (Annex A, x and y axes),
//    H(s) = (2ζω s + ω²) / (s² + 2ζω s + ω²), f_n = 2.125 Hz, ζ = 0.22, discretised exactly for
//    an input linear between samples.
//  - z: the standard's recurrent neural network (Annex A, z axis), 8 past inputs, 4 past outputs,
//    7 tanh neurons.
//  - Peaks A_ik of each response between zero crossings (x, y: both signs, |peak|; z: positive
//    peaks only, compression), the dose D_k = (Σ A_ik⁶)^(1/6), the daily dose
//    D_kd = D_k (t_d / t_m)^(1/6), the equivalent static compression dose
//    S_ed = (Σ_k (m_k D_kd)⁶)^(1/6) and the factor R against the age-dependent ultimate strength.
#include <array>
#include <complex>
#include <cstddef>
#include <memory>
#include <vector>

#include "busride/evaluator/weighting.hpp"

namespace busride::linear {
class stepper;
}

namespace busride::evaluator {

inline constexpr double shock_rate_hz = 160.0;  // Annex A: the models run at 160 Hz

// The exposure the doses are scaled to. Defaults: see docs/models.md#iso-2631-5-spinal-dose
// (t_d: an 8-hour working day; b, n, N: the values of the standard's worked use, see the docs).
struct shock_options {
  double daily_exposure_h = 8.0;  // t_d, hours of such exposure per day
  double start_age_years = 20.0;  // b, age at the start of exposure
  int exposure_years = 20;        // n, years of exposure
  double days_per_year = 240.0;   // N, exposure days per year
};
// Throws std::invalid_argument naming the option for a value outside its range.
void check(const shock_options& o);

// The standard's constants (ISO 2631-5:2004 Annex A).
inline constexpr double spine_xy_natural_hz = 2.125;  // f_n of the x and y model
inline constexpr double spine_xy_damping = 0.22;      // ζ of the x and y model
inline constexpr double shock_m_x = 0.015;            // MPa per m/s², S_ed
inline constexpr double shock_m_y = 0.035;
inline constexpr double shock_m_z = 0.032;
inline constexpr double ultimate_strength_at_0_mpa = 6.75;  // S_ui = 6.75 − 0.066 (b + i)
inline constexpr double ultimate_strength_per_year_mpa = 0.066;
inline constexpr double static_stress_mpa = 0.25;  // c, the static stress from gravity

// x and y spine model at 160 Hz: acceleration of the spine from the seat acceleration (m/s²).
class spine_sdof {
 public:
  spine_sdof();
  ~spine_sdof();
  spine_sdof(spine_sdof&&) noexcept;
  spine_sdof& operator=(spine_sdof&&) noexcept;
  double process(double a_seat);
  // The analog transfer function of the standard at f_hz.
  static std::complex<double> analog_response(double f_hz);

 private:
  // r = spine − seat: r̈ + 2ζω ṙ + ω² r = −a_seat, integrated exactly for an input linear
  // between the 160 Hz samples (the exact stepper of busride_linear); a_spine = −2ζω ṙ − ω² r.
  std::unique_ptr<linear::stepper> stepper_;
  double u_prev_ = 0;
  struct inputs;                    // the stepper's inputs, reused sample after sample
  std::unique_ptr<inputs> inputs_;  // (no allocation per sample)
};

// z spine model at 160 Hz: the recurrent neural network, started at its own rest state.
class spine_network_z {
 public:
  spine_network_z();
  double process(double a_seat);

 private:
  double evaluate(double a_lag_input_head) const;
  std::array<double, 8> in_{};   // a_z(t−1) … a_z(t−8)
  std::array<double, 4> out_{};  // a_lz(t−1) … a_lz(t−4)
};

// Peaks of a response between zero crossings, as Σ A⁶. A zero sample ends a half-cycle.
class peak_dose {
 public:
  explicit peak_dose(bool positive_only) : positive_only_(positive_only) {}
  void add(double a);
  std::size_t peaks() const;
  // (Σ A_i⁶)^(1/6) including the half-cycle still open.
  double dose() const;

 private:
  bool positive_only_;
  long double sum6_ = 0;
  std::size_t closed_ = 0;
  int sign_ = 0;
  double extreme_ = 0;
};

// (Σ A_i⁶)^(1/6) of a sampled response (both signs unless positive_only).
double dose_of(const std::vector<double>& response, bool positive_only);

struct shock_result {
  double measured_s = 0;             // t_m
  std::size_t samples_160 = 0;       // samples at 160 Hz
  double d_x = 0, d_y = 0, d_z = 0;  // D_k, m/s²
  double d_xd = 0, d_yd = 0, d_zd = 0;
  double s_ed = 0;  // MPa
  double r = 0;
};

// D_kd = D_k (t_d / t_m)^(1/6).
double daily_dose(double dose, double measured_s, double daily_s);
// S_ed = (Σ (m_k D_kd)⁶)^(1/6), MPa.
double compression_dose(double d_xd, double d_yd, double d_zd);
// R = (Σ_{i=1..n} (S_ed N^(1/6) / (S_ui − c))⁶)^(1/6). Throws std::invalid_argument when the
// ultimate strength falls to the static stress within the exposure years (beyond the model).
double risk_factor(double s_ed, const shock_options& o);

// The whole method on a seat-surface record sampled at fs_hz, sample by sample.
class shock_accumulator {
 public:
  // Throws std::invalid_argument for fs_hz < 160 Hz or bad options.
  explicit shock_accumulator(double fs_hz, const shock_options& options = {});
  // Seat-surface accelerations (m/s², z positive up, without gravity).
  void add(double a_x, double a_y, double a_z);
  shock_result result() const;

 private:
  struct axis_input {
    std::vector<biquad> sections;
    std::vector<double> state;
  };
  double low_pass(axis_input& in, double v, bool first);
  double fs_hz_;
  shock_options options_;
  std::array<axis_input, 3> lp_;
  std::size_t count_ = 0;
  std::size_t next_160_ = 0;
  std::array<double, 3> prev_{};
  spine_sdof x_, y_;
  spine_network_z z_;
  peak_dose px_{false}, py_{false}, pz_{true};
};

// The ISO 2631-5 metrics on point `seat`, in this order.
struct shock_metric_def {
  const char* name;
  const char* unit;
};
const std::vector<shock_metric_def>& shock_metrics();
std::vector<double> shock_values(const shock_result& r);  // in shock_metrics() order

}  // namespace busride::evaluator
