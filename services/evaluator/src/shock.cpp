#include "busride/evaluator/shock.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "busride/common/time.hpp"
#include "busride/evaluator/filters.hpp"
#include "busride/linear/linear_system.hpp"

namespace busride::evaluator {
namespace {

// ISO 2631-5:2004, Annex A, z axis: the weights of the recurrent neural network as the standard
// tabulates them. Rows 1-4: w_kj of the past outputs a_lz(t−k); rows 5-12: w_kj of the past
// inputs a_z(t−k+4), i.e. a_z(t−1) … a_z(t−8); row 13: the neurons' biases w_13j; one column
// per neuron j = 1 … 7. Checked against the transcription in Project Chrono
// (src/chrono/utils/ChFilters.cpp), the one public copy found.
constexpr double network_w[13][7] = {
    {0.00130, 0.01841, -0.00336, 0.01471, 0.00174, 0.00137, 0.00145},
    {-0.00646, -0.00565, -0.00539, 0.01544, -0.00542, 0.00381, 0.00497},
    {-0.00091, -0.02073, 0.00708, -0.00091, 0.00255, -0.00216, 0.01001},
    {0.00898, -0.02626, 0.00438, -0.00595, -0.00774, -0.00034, 0.01280},
    {0.00201, 0.00579, 0.00330, -0.00065, -0.00459, -0.00417, -0.00468},
    {0.00158, 0.00859, 0.00166, 0.00490, -0.00546, 0.00057, -0.00797},
    {0.00361, 0.00490, 0.00452, 0.00079, -0.00604, -0.00638, -0.00529},
    {0.00167, -0.00098, 0.00743, 0.00795, -0.01095, 0.00627, -0.00341},
    {-0.00078, -0.00261, 0.00771, 0.00600, -0.00908, 0.00504, 0.00135},
    {-0.00405, -0.00210, 0.00520, 0.00176, -0.00465, -0.00198, 0.00451},
    {-0.00563, 0.00218, -0.00105, 0.00195, 0.00296, -0.00190, 0.00306},
    {-0.00372, 0.00037, -0.00045, -0.00197, 0.00289, -0.00448, 0.00216},
    {-0.31088, -0.95883, -0.67105, 0.14423, 0.04063, 0.07029, 1.03300}};
// The output layer: W_j of neuron j = 1 … 7, then the output bias W_8 (same source).
constexpr double network_out[8] = {57.96539, 52.32773,  49.78227, 53.16885,
                                   56.02619, -27.79550, 72.34446, 21.51959};

// The anti-alias low-pass before the 160 Hz resampling: just under its 80 Hz Nyquist frequency.
constexpr double resample_cutoff_hz = 75.0;

double omega_n() {
  return 2.0 * std::numbers::pi * spine_xy_natural_hz;
}

}  // namespace

void check(const shock_options& o) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("ISO 2631-5: " + what); };
  if (!(o.daily_exposure_h > 0) || !std::isfinite(o.daily_exposure_h) || o.daily_exposure_h > 24)
    fail("daily exposure must be more than 0 and at most 24 hours, got " +
         std::to_string(o.daily_exposure_h));
  if (!(o.start_age_years >= 0) || !(o.start_age_years < 100))
    fail("age at the start of exposure must be 0 to 100 years, got " +
         std::to_string(o.start_age_years));
  if (o.exposure_years < 1 || o.exposure_years > 80)
    fail("years of exposure must be 1 to 80, got " + std::to_string(o.exposure_years));
  if (!(o.days_per_year > 0) || !(o.days_per_year <= 366))
    fail("exposure days per year must be more than 0 and at most 366, got " +
         std::to_string(o.days_per_year));
}

struct spine_sdof::inputs {
  Eigen::VectorXd u0 = Eigen::VectorXd::Zero(1), u1 = Eigen::VectorXd::Zero(1);
};

spine_sdof::spine_sdof() : inputs_(std::make_unique<inputs>()) {
  const double w = omega_n(), z = spine_xy_damping;
  linear::state_space ss;
  ss.a = Eigen::Matrix2d{{0.0, 1.0}, {-w * w, -2.0 * z * w}};
  ss.b = Eigen::Vector2d{0.0, -1.0};
  // 1/160 s = 6.25 ms exactly in int64 ns.
  stepper_ = linear::make_exact_stepper(ss, static_cast<common::time_ns>(1e9 / shock_rate_hz));
  stepper_->reset(Eigen::Vector2d::Zero());
}
spine_sdof::~spine_sdof() = default;
spine_sdof::spine_sdof(spine_sdof&&) noexcept = default;
spine_sdof& spine_sdof::operator=(spine_sdof&&) noexcept = default;

double spine_sdof::process(double a_seat) {
  inputs_->u0.setConstant(1, u_prev_);
  inputs_->u1.setConstant(1, a_seat);
  stepper_->advance(inputs_->u0, inputs_->u1);
  u_prev_ = a_seat;
  const auto& x = stepper_->state();
  const double w = omega_n();
  return -w * w * x(0) - 2.0 * spine_xy_damping * w * x(1);
}

std::complex<double> spine_sdof::analog_response(double f_hz) {
  const double w = omega_n(), z = spine_xy_damping;
  const std::complex<double> s(0.0, 2.0 * std::numbers::pi * f_hz);
  return (2.0 * z * w * s + w * w) / (s * s + 2.0 * z * w * s + w * w);
}

spine_network_z::spine_network_z() {
  // The network's output with no input is not exactly 0 (its biases leave about −0.04 m/s²):
  // run it on zero input to that rest state first, so a record starts without a transient.
  for (int i = 0; i < 4000; ++i) process(0.0);
}

double spine_network_z::evaluate(double) const {
  double y = network_out[7];
  for (int j = 0; j < 7; ++j) {
    double s = network_w[12][j];
    for (int k = 0; k < 4; ++k) s += network_w[k][j] * out_[k];
    for (int k = 0; k < 8; ++k) s += network_w[4 + k][j] * in_[k];
    y += network_out[j] * std::tanh(s);
  }
  return y;
}

double spine_network_z::process(double a_seat) {
  // a_lz(t) from a_z(t−1 … t−8) and a_lz(t−1 … t−4); then a_z(t) joins the inputs.
  const double y = evaluate(0.0);
  std::copy_backward(in_.begin(), in_.end() - 1, in_.end());
  in_[0] = a_seat;
  std::copy_backward(out_.begin(), out_.end() - 1, out_.end());
  out_[0] = y;
  return y;
}

void peak_dose::add(double a) {
  const int s = a > 0 ? 1 : (a < 0 ? -1 : 0);
  if (s != sign_) {
    if (sign_ != 0 && (!positive_only_ || sign_ > 0)) {
      const long double p2 = static_cast<long double>(extreme_) * extreme_;
      sum6_ += p2 * p2 * p2;
      ++closed_;
    }
    sign_ = s;
    extreme_ = 0;
  }
  extreme_ = std::max(extreme_, std::abs(a));
}

std::size_t peak_dose::peaks() const {
  return closed_ + (sign_ != 0 && (!positive_only_ || sign_ > 0) ? 1 : 0);
}

double peak_dose::dose() const {
  long double sum = sum6_;
  if (sign_ != 0 && (!positive_only_ || sign_ > 0)) {
    const long double p2 = static_cast<long double>(extreme_) * extreme_;
    sum += p2 * p2 * p2;
  }
  return std::pow(static_cast<double>(sum), 1.0 / 6.0);
}

double dose_of(const std::vector<double>& response, bool positive_only) {
  peak_dose d(positive_only);
  for (double v : response) d.add(v);
  return d.dose();
}

double daily_dose(double dose, double measured_s, double daily_s) {
  if (!(measured_s > 0)) return 0.0;
  return dose * std::pow(daily_s / measured_s, 1.0 / 6.0);
}

double compression_dose(double d_xd, double d_yd, double d_zd) {
  const double x = std::pow(shock_m_x * d_xd, 6.0), y = std::pow(shock_m_y * d_yd, 6.0),
               z = std::pow(shock_m_z * d_zd, 6.0);
  return std::pow(x + y + z, 1.0 / 6.0);
}

double risk_factor(double s_ed, const shock_options& o) {
  check(o);
  const double per_year = s_ed * std::pow(o.days_per_year, 1.0 / 6.0);
  long double sum = 0;
  for (int i = 1; i <= o.exposure_years; ++i) {
    const double s_ui =
        ultimate_strength_at_0_mpa - ultimate_strength_per_year_mpa * (o.start_age_years + i);
    const double margin = s_ui - static_stress_mpa;
    if (!(margin > 0))
      throw std::invalid_argument(
          "ISO 2631-5: the ultimate strength of the spine reaches the static stress at age " +
          std::to_string(o.start_age_years + i) +
          " years, beyond the model; lower the age or the years of exposure");
    sum += std::pow(per_year / margin, 6.0);
  }
  return std::pow(static_cast<double>(sum), 1.0 / 6.0);
}

shock_accumulator::shock_accumulator(double fs_hz, const shock_options& options)
    : fs_hz_(fs_hz), options_(options) {
  if (!(fs_hz >= shock_rate_hz) || !std::isfinite(fs_hz))
    throw std::invalid_argument("ISO 2631-5 needs a record sampled at 160 Hz or more, got " +
                                std::to_string(fs_hz) + " Hz");
  check(options);
  if (fs_hz > 2.0 * resample_cutoff_hz + 10.0)
    for (auto& in : lp_) {
      in.sections = butterworth_lowpass_sections(fs_hz, resample_cutoff_hz);
      in.state.assign(4 * in.sections.size(), 0.0);
    }
}

double shock_accumulator::low_pass(axis_input& in, double v, bool first) {
  for (std::size_t i = 0; i < in.sections.size(); ++i) {
    const auto& q = in.sections[i];
    double* s = &in.state[4 * i];              // x1, x2, y1, y2 (direct form I)
    if (first) s[0] = s[1] = s[2] = s[3] = v;  // unit DC gain: settled on the first sample
    const double y = q.b0 * v + q.b1 * s[0] + q.b2 * s[1] - q.a1 * s[2] - q.a2 * s[3];
    s[1] = s[0], s[0] = v, s[3] = s[2], s[2] = y;
    v = y;
  }
  return v;
}

void shock_accumulator::add(double a_x, double a_y, double a_z) {
  if (!std::isfinite(a_x) || !std::isfinite(a_y) || !std::isfinite(a_z))
    throw std::invalid_argument("ISO 2631-5: sample " + std::to_string(count_) +
                                " is not a finite number");
  const bool first = count_ == 0;
  const std::array<double, 3> v{low_pass(lp_[0], a_x, first), low_pass(lp_[1], a_y, first),
                                low_pass(lp_[2], a_z, first)};
  // Every 160 Hz instant j/160 up to this sample's k/fs, linear between samples k−1 and k.
  const auto k = static_cast<double>(count_);
  while (static_cast<double>(next_160_) * fs_hz_ <= shock_rate_hz * k) {
    const double t = static_cast<double>(next_160_) * fs_hz_ / shock_rate_hz;  // in samples
    const double f = first ? 1.0 : t - (k - 1.0);
    std::array<double, 3> r{};
    for (int a = 0; a < 3; ++a) r[a] = first ? v[a] : prev_[a] + (v[a] - prev_[a]) * f;
    px_.add(x_.process(r[0]));
    py_.add(y_.process(r[1]));
    pz_.add(z_.process(r[2]));
    ++next_160_;
  }
  prev_ = v;
  ++count_;
}

shock_result shock_accumulator::result() const {
  shock_result r;
  r.measured_s = static_cast<double>(count_) / fs_hz_;
  r.samples_160 = next_160_;
  r.d_x = px_.dose();
  r.d_y = py_.dose();
  r.d_z = pz_.dose();
  const double daily_s = options_.daily_exposure_h * 3600.0;
  r.d_xd = daily_dose(r.d_x, r.measured_s, daily_s);
  r.d_yd = daily_dose(r.d_y, r.measured_s, daily_s);
  r.d_zd = daily_dose(r.d_z, r.measured_s, daily_s);
  r.s_ed = compression_dose(r.d_xd, r.d_yd, r.d_zd);
  r.r = risk_factor(r.s_ed, options_);
  return r;
}

const std::vector<shock_metric_def>& shock_metrics() {
  static const std::vector<shock_metric_def> all{
      {"shock_d_x_mps2", "m/s^2"},  {"shock_d_y_mps2", "m/s^2"}, {"shock_d_z_mps2", "m/s^2"},
      {"shock_d_zd_mps2", "m/s^2"}, {"shock_s_ed_mpa", "MPa"},   {"shock_r", "1"}};
  return all;
}

std::vector<double> shock_values(const shock_result& r) {
  return {r.d_x, r.d_y, r.d_z, r.d_zd, r.s_ed, r.r};
}

}  // namespace busride::evaluator
