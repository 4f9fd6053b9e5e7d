#include "busride/evaluator/weighting.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace busride::evaluator {
namespace {

constexpr double two_pi = 2.0 * std::numbers::pi;
constexpr double q_band = 0.70710678118654752;  // Q1 = Q2 = 1/sqrt(2)

// Analog section (n0 + n1 s + n2 s^2) / (d0 + d1 s + s^2).
struct analog_section {
  double n0, n1, n2, d0, d1;
  std::complex<double> at(std::complex<double> s) const {
    return (n0 + n1 * s + n2 * s * s) / (d0 + d1 * s + s * s);
  }
};

std::vector<analog_section> analog_sections(weighting w) {
  const weighting_parameters p = parameters(w);
  std::vector<analog_section> out;
  if (w == weighting::none) return out;
  const double w1 = two_pi * p.f1, w2 = two_pi * p.f2;
  out.push_back({0.0, 0.0, 1.0, w1 * w1, w1 / q_band});      // Hh: high-pass
  out.push_back({w2 * w2, 0.0, 0.0, w2 * w2, w2 / q_band});  // Hl: low-pass
  if (p.f4 > 0) {                                            // Ht: acceleration-velocity transition
    const double w4 = two_pi * p.f4;
    const double n1 = p.f3 > 0 ? w4 * w4 / (two_pi * p.f3) : 0.0;
    out.push_back({w4 * w4, n1, 0.0, w4 * w4, w4 / p.q4});
  }
  if (p.f5 > 0) {  // Hs: upward step
    const double w5 = two_pi * p.f5, w6 = two_pi * p.f6;
    out.push_back({p.k * w5 * w5, p.k * w5 / p.q5, p.k, w6 * w6, w6 / p.q6});
  }
  return out;
}

std::complex<double> biquad_response(const biquad& b, double omega) {
  const std::complex<double> z1 = std::polar(1.0, -omega);
  const std::complex<double> z2 = z1 * z1;
  return (b.b0 + b.b1 * z1 + b.b2 * z2) / (1.0 + b.a1 * z1 + b.a2 * z2);
}

// Poles matched exactly (z = e^{pT}); numerator fitted to the analog |H|^2 (see header).
biquad design_section(const analog_section& a, double fs) {
  const double T = 1.0 / fs;
  biquad b;
  const double disc = a.d1 * a.d1 - 4.0 * a.d0;
  if (disc < 0) {
    const std::complex<double> p(-a.d1 / 2.0, std::sqrt(-disc) / 2.0);
    const std::complex<double> z = std::exp(p * T);
    b.a1 = -2.0 * z.real();
    b.a2 = std::norm(z);
  } else {
    const double z1 = std::exp((-a.d1 + std::sqrt(disc)) / 2.0 * T);
    const double z2 = std::exp((-a.d1 - std::sqrt(disc)) / 2.0 * T);
    b.a1 = -(z1 + z2);
    b.a2 = z1 * z2;
  }
  // |B(e^{jw})|^2 = B0 (1-s) + B1 s + B2 4 s (1-s), s = sin^2(w/2), with B0 = B(1)^2,
  // B1 = B(-1)^2, B2 = -4 b0 b2: linear in (B0, B1, B2), so the fit is linear least squares.
  const bool dc_zero = a.n0 == 0.0;  // keep an exact zero at DC (high-pass)
  const int n_grid = 400;
  const double f_lo = 0.01, f_hi = 0.49 * fs;
  const int n_unknown = dc_zero ? 2 : 3;
  Eigen::MatrixXd m(n_grid, n_unknown);
  Eigen::VectorXd rhs = Eigen::VectorXd::Ones(n_grid);
  for (int i = 0; i < n_grid; ++i) {
    const double f = f_lo * std::pow(f_hi / f_lo, static_cast<double>(i) / (n_grid - 1));
    const double omega = two_pi * f * T;
    const double s = std::sin(omega / 2.0) * std::sin(omega / 2.0);
    const std::complex<double> zi = std::polar(1.0, -omega);
    const double den = std::norm(1.0 + b.a1 * zi + b.a2 * zi * zi);
    const double target = std::norm(a.at({0.0, two_pi * f})) * den;
    // Full weight over the band ISO 2631-1 rates (to 80 Hz, with margin); a light weight above
    // keeps the response there close without spoiling the band that matters.
    const double wt = f <= 100.0 ? 1.0 : 0.03;
    rhs(i) = wt;
    int c = 0;
    if (!dc_zero) m(i, c++) = wt * (1.0 - s) / target;
    m(i, c++) = wt * s / target;
    m(i, c++) = wt * 4.0 * s * (1.0 - s) / target;
  }
  Eigen::VectorXd scale = m.colwise().norm().transpose();
  for (int c = 0; c < n_unknown; ++c) m.col(c) /= scale(c);
  Eigen::VectorXd x = m.colPivHouseholderQr().solve(rhs);
  for (int c = 0; c < n_unknown; ++c) x(c) /= scale(c);
  const double B0 = dc_zero ? 0.0 : x(0);
  const double B1 = x(n_unknown - 2);
  const double B2 = x(n_unknown - 1);
  const double r0 = std::sqrt(std::max(B0, 0.0)), r1 = std::sqrt(std::max(B1, 0.0));
  const double w = (r0 + r1) / 2.0;
  const double root = std::sqrt(std::max(w * w + B2, 0.0));
  b.b0 = (w + root) / 2.0;
  b.b1 = (r0 - r1) / 2.0;
  b.b2 = b.b0 != 0.0 ? -B2 / (4.0 * b.b0) : 0.0;
  return b;
}

}  // namespace

std::string_view to_string(weighting w) {
  switch (w) {
    case weighting::none:
      return "none";
    case weighting::band_limiting:
      return "band";
    case weighting::wk:
      return "wk";
    case weighting::wd:
      return "wd";
    case weighting::wc:
      return "wc";
    case weighting::we:
      return "we";
    case weighting::wb:
      return "wb";
  }
  return "?";
}

std::optional<weighting> parse_weighting(std::string_view text) {
  std::string t(text);
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
  for (weighting w : {weighting::none, weighting::band_limiting, weighting::wk, weighting::wd,
                      weighting::wc, weighting::we, weighting::wb})
    if (t == to_string(w)) return w;
  return std::nullopt;
}

weighting_parameters parameters(weighting w) {
  // ISO 2631-1:1997 Table A.2 (Q1 = Q2 = 1/sqrt 2).
  switch (w) {
    case weighting::none:
      return {};
    case weighting::band_limiting:
      return {0.4, 100.0};
    case weighting::wk:
      return {0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91};
    case weighting::wd:
      return {0.4, 100.0, 2.0, 2.0, 0.63};
    case weighting::wc:
      return {0.4, 100.0, 8.0, 8.0, 0.63};
    case weighting::we:
      return {0.4, 100.0, 1.0, 1.0, 0.63};
    case weighting::wb:
      // BS 6841:1987 Wb: band limits 0.4 and 100 Hz, a-v transition f3 = f4 = 16 Hz, Q4 = 0.55,
      // upward step f5 = 2.5 Hz, Q5 = 0.9, f6 = 4 Hz, Q6 = 0.95, gain K = 0.4 on a step that is 1
      // at 0 Hz, i.e. 1.024 in this form (ISO 8041-1's table of weightings gives Wb as
      // 1.024; tests/data/README.md names both sources).
      return {0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 0.4 * (4.0 / 2.5) * (4.0 / 2.5)};
  }
  return {};
}

std::complex<double> analytic_response(weighting w, double f_hz) {
  const std::complex<double> s(0.0, two_pi * f_hz);
  std::complex<double> h = 1.0;
  for (const auto& sec : analog_sections(w)) h *= sec.at(s);
  return h;
}

weighting_filter::weighting_filter(weighting w, double fs_hz) : kind_(w), fs_(fs_hz) {
  if (!(fs_hz >= min_sample_rate_hz && fs_hz <= max_sample_rate_hz))
    throw std::invalid_argument("sample rate " + std::to_string(fs_hz) + " Hz is outside the " +
                                "range supported by the " + std::string(to_string(w)) +
                                " weighting filter (250 Hz to 10 kHz)");
  for (const auto& sec : analog_sections(w)) sections_.push_back(design_section(sec, fs_hz));
  state_.assign(2 * sections_.size(), 0.0);
}

double weighting_filter::process(double x) {
  for (std::size_t k = 0; k < sections_.size(); ++k) {
    const biquad& b = sections_[k];
    double& s1 = state_[2 * k];
    double& s2 = state_[2 * k + 1];
    const double y = b.b0 * x + s1;
    s1 = b.b1 * x - b.a1 * y + s2;
    s2 = b.b2 * x - b.a2 * y;
    x = y;
  }
  return x;
}

void weighting_filter::filter(std::span<const double> in, std::span<double> out) {
  if (out.size() < in.size()) throw std::invalid_argument("weighting_filter: output too short");
  for (std::size_t i = 0; i < in.size(); ++i) out[i] = process(in[i]);
}

void weighting_filter::set_memory(std::span<const double> memory) {
  if (memory.size() != state_.size())
    throw std::invalid_argument("weighting filter memory of " + std::to_string(memory.size()) +
                                " values, the filter has " + std::to_string(state_.size()));
  std::copy(memory.begin(), memory.end(), state_.begin());
}

void weighting_filter::reset() {
  std::fill(state_.begin(), state_.end(), 0.0);
}

void weighting_filter::settle(double x0) {
  // DF2T steady state of each section for a constant input u with output y = G u:
  // s1 = y - b0 u, s2 = b2 u - a2 y. The output of one section is the input of the next.
  double u = x0;
  for (std::size_t k = 0; k < sections_.size(); ++k) {
    const biquad& b = sections_[k];
    const double y = u * (b.b0 + b.b1 + b.b2) / (1.0 + b.a1 + b.a2);
    state_[2 * k] = y - b.b0 * u;
    state_[2 * k + 1] = b.b2 * u - b.a2 * y;
    u = y;
  }
}

std::complex<double> weighting_filter::response(double f_hz) const {
  std::complex<double> h = 1.0;
  for (const auto& b : sections_) h *= biquad_response(b, two_pi * f_hz / fs_);
  return h;
}

std::vector<double> apply_weighting(std::span<const double> signal, double fs_hz, weighting w,
                                    bool settle) {
  weighting_filter filt(w, fs_hz);
  if (settle && !signal.empty()) filt.settle(signal[0]);
  std::vector<double> out(signal.size());
  filt.filter(signal, out);
  return out;
}

}  // namespace busride::evaluator
