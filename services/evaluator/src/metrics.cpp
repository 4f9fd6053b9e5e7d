#include "busride/evaluator/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace busride::evaluator {

std::string_view to_string(zone z) {
  switch (z) {
    case zone::below:
      return "below";
    case zone::within:
      return "within";
    case zone::above:
      return "above";
  }
  return "?";
}

double rms(std::span<const double> x) {
  if (x.empty()) return 0.0;
  long double s = 0;  // long double: records of 10^7 samples keep their last digits
  for (double v : x) s += static_cast<long double>(v) * v;
  return std::sqrt(static_cast<double>(s / x.size()));
}

double vdv(std::span<const double> a_w, double fs_hz) {
  long double s = 0;
  for (double v : a_w) {
    const long double v2 = static_cast<long double>(v) * v;
    s += v2 * v2;
  }
  return std::pow(static_cast<double>(s / fs_hz), 0.25);
}

std::vector<double> running_rms_linear(std::span<const double> a_w, double fs_hz, double tau_s) {
  // ISO 2631-1 Formula 2 as a rectangular window of round(tau·fs) samples; prefix sums in long
  // double so the sliding difference does not lose precision over long records.
  const auto window = static_cast<std::size_t>(std::llround(tau_s * fs_hz));
  if (window == 0) throw std::invalid_argument("running r.m.s.: tau shorter than one sample");
  std::vector<double> out(a_w.size());
  std::vector<long double> prefix(a_w.size() + 1, 0.0L);
  for (std::size_t i = 0; i < a_w.size(); ++i)
    prefix[i + 1] = prefix[i] + static_cast<long double>(a_w[i]) * a_w[i];
  for (std::size_t i = 0; i < a_w.size(); ++i) {
    const std::size_t lo = i + 1 >= window ? i + 1 - window : 0;
    const long double sum = prefix[i + 1] - prefix[lo];
    out[i] = std::sqrt(std::max(0.0, static_cast<double>(sum / window)));
  }
  return out;
}

std::vector<double> running_rms_exponential(std::span<const double> a_w, double fs_hz,
                                            double tau_s) {
  // ISO 2631-1 Formula 3 (ISO 8041 exponential averaging): (1/tau) ∫ a^2(t) e^{(t-t0)/tau} dt,
  // exact for a signal held constant over each sample interval.
  const double alpha = std::exp(-1.0 / (tau_s * fs_hz));
  std::vector<double> out(a_w.size());
  double y = 0;
  for (std::size_t i = 0; i < a_w.size(); ++i) {
    y = alpha * y + (1.0 - alpha) * a_w[i] * a_w[i];
    out[i] = std::sqrt(y);
  }
  return out;
}

std::vector<std::string> shock_reasons(double a_w, double vdv, double mtvv, double crest_factor,
                                       double duration_s) {
  std::vector<std::string> why;
  if (!(a_w > 0.0) || !(duration_s > 0.0)) return why;
  char text[96];
  if (crest_factor > 9.0) {
    std::snprintf(text, sizeof text, "crest factor %.3g > 9", crest_factor);
    why.emplace_back(text);
  }
  if (const double r = mtvv / a_w; r > 1.5) {
    std::snprintf(text, sizeof text, "MTVV / a_w %.3g > 1.5", r);
    why.emplace_back(text);
  }
  if (const double r = vdv / (a_w * std::pow(duration_s, 0.25)); r > 1.75) {
    std::snprintf(text, sizeof text, "VDV / (a_w T^1/4) %.3g > 1.75", r);
    why.emplace_back(text);
  }
  return why;
}

std::vector<std::string> comfort_bands(double a_v) {
  struct band {
    double lo, hi;
    const char* name;
  };
  static const band bands[] = {
      {-1.0, 0.315, "not uncomfortable"}, {0.315, 0.63, "a little uncomfortable"},
      {0.5, 1.0, "fairly uncomfortable"}, {0.8, 1.6, "uncomfortable"},
      {1.25, 2.5, "very uncomfortable"},  {2.0, INFINITY, "extremely uncomfortable"}};
  std::vector<std::string> out;
  for (const auto& b : bands)
    if (a_v >= b.lo && a_v < b.hi) out.emplace_back(b.name);
  return out;
}

double vector_sum(double awx, double awy, double awz, axis_factors k) {
  return std::sqrt(k.kx * k.kx * awx * awx + k.ky * k.ky * awy * awy + k.kz * k.kz * awz * awz);
}

std::pair<double, double> health_caution_zone(double hours) {
  if (!(hours > 0.0) || !std::isfinite(hours))
    throw std::invalid_argument("daily exposure duration must be a positive number of hours");
  const double scale = std::sqrt(8.0 / hours);
  return {0.45 * scale, 0.9 * scale};
}

exposure_assessment assess_exposure(double k_a_w, double k_vdv, double measured_s, double hours) {
  exposure_assessment e;
  const auto [lo, hi] = health_caution_zone(hours);
  e.hours = hours;
  e.a8 = k_a_w * std::sqrt(hours / 8.0);
  e.vdv_exposure = measured_s > 0 ? k_vdv * std::pow(hours * 3600.0 / measured_s, 0.25) : 0.0;
  auto classify = [](double v, double lower, double upper) {
    return v < lower ? zone::below : (v <= upper ? zone::within : zone::above);
  };
  e.eu_a8 = classify(e.a8, eu_a8_action, eu_a8_limit);
  e.eu_vdv = classify(e.vdv_exposure, eu_vdv_action, eu_vdv_limit);
  e.caution_lower = lo;
  e.caution_upper = hi;
  e.health_caution = classify(k_a_w, lo, hi);
  return e;
}

channel_accumulator::channel_accumulator(double fs_hz, weighting w,
                                         const evaluation_options& options)
    : fs_hz_(fs_hz), w_(w), options_(options) {
  if (!(fs_hz > 0.0) || !std::isfinite(fs_hz))
    throw std::invalid_argument("sample rate must be positive");
  if (!(options.tau_s > 0.0)) throw std::invalid_argument("tau must be positive");
  if (w != weighting::none) filter_.emplace(w, fs_hz);
  // The window and the smoothing factor of running_rms_linear / running_rms_exponential.
  const auto window = static_cast<std::size_t>(std::llround(options.tau_s * fs_hz));
  if (window == 0) throw std::invalid_argument("running r.m.s.: tau shorter than one sample");
  prefix_ring_.assign(window, 0.0L);
  alpha_ = std::exp(-1.0 / (options.tau_s * fs_hz));
}

void channel_accumulator::add(double acc) {
  if (!std::isfinite(acc))
    throw std::invalid_argument("sample " + std::to_string(count_) + " is not a finite number");
  raw_sum2_ += static_cast<long double>(acc) * acc;
  double a = acc;
  if (filter_) {
    if (count_ == 0 && options_.settle_on_first_sample) filter_->settle(acc);
    a = filter_->process(acc);
  }
  ++count_;
  const long double a2 = static_cast<long double>(a) * a;
  sum2_ += a2;
  sum4_ += a2 * a2;
  peak_ = std::max(peak_, std::abs(a));
  // prefix[i+1] - prefix[i+1-window]; the ring slot of i+1 holds prefix[i+1-window] (0 before).
  prefix_ += a2;
  long double& slot = prefix_ring_[count_ % prefix_ring_.size()];
  const long double sum = prefix_ - slot;
  slot = prefix_;
  mtvv_ = std::max(mtvv_, std::sqrt(std::max(0.0, static_cast<double>(sum / prefix_ring_.size()))));
  exp_mean_square_ = alpha_ * exp_mean_square_ + (1.0 - alpha_) * a * a;
  mtvv_exponential_ = std::max(mtvv_exponential_, std::sqrt(exp_mean_square_));
}

// count, the sums, peak, running maxima, then the filter's memory and the window's ring.
std::vector<long double> channel_accumulator::save() const {
  std::vector<long double> s{static_cast<long double>(count_),
                             raw_sum2_,
                             sum2_,
                             sum4_,
                             peak_,
                             prefix_,
                             mtvv_,
                             exp_mean_square_,
                             mtvv_exponential_};
  if (filter_) s.insert(s.end(), filter_->memory().begin(), filter_->memory().end());
  s.insert(s.end(), prefix_ring_.begin(), prefix_ring_.end());
  return s;
}

void channel_accumulator::restore(std::span<const long double> s) {
  const std::size_t memory = filter_ ? filter_->memory().size() : 0;
  if (s.size() != 9 + memory + prefix_ring_.size())
    throw std::invalid_argument("a channel state of " + std::to_string(s.size()) +
                                " values, this channel's has " +
                                std::to_string(9 + memory + prefix_ring_.size()));
  count_ = static_cast<std::size_t>(s[0]);
  raw_sum2_ = s[1];
  sum2_ = s[2];
  sum4_ = s[3];
  peak_ = static_cast<double>(s[4]);
  prefix_ = s[5];
  mtvv_ = static_cast<double>(s[6]);
  exp_mean_square_ = static_cast<double>(s[7]);
  mtvv_exponential_ = static_cast<double>(s[8]);
  if (filter_) {
    std::vector<double> m(s.begin() + 9, s.begin() + 9 + static_cast<std::ptrdiff_t>(memory));
    filter_->set_memory(m);
  }
  std::copy(s.begin() + 9 + static_cast<std::ptrdiff_t>(memory), s.end(), prefix_ring_.begin());
}

double channel_accumulator::unweighted_rms() const {
  if (count_ == 0) return 0.0;
  return std::sqrt(static_cast<double>(raw_sum2_ / count_));
}

channel_metrics channel_accumulator::result() const {
  if (count_ == 0) throw std::invalid_argument("cannot evaluate an empty signal");
  channel_metrics m;
  m.w = w_;
  m.fs_hz = fs_hz_;
  m.duration_s = static_cast<double>(count_) / fs_hz_;
  m.a_w = std::sqrt(static_cast<double>(sum2_ / count_));
  m.vdv = std::pow(static_cast<double>(sum4_ / fs_hz_), 0.25);
  m.peak = peak_;
  m.mtvv = mtvv_;
  m.mtvv_exponential = mtvv_exponential_;
  if (m.a_w > 0) {
    m.crest_factor = m.peak / m.a_w;
    m.mtvv_ratio = m.mtvv / m.a_w;
    m.vdv_ratio = m.vdv / (m.a_w * std::pow(m.duration_s, 0.25));
  }
  m.comfort_bands = comfort_bands(m.a_w);
  if (options_.exposure_h)
    m.exposure = assess_exposure(options_.health_k * m.a_w, options_.health_k * m.vdv, m.duration_s,
                                 *options_.exposure_h);
  return m;
}

channel_metrics evaluate_weighted(std::span<const double> a_w, double fs_hz,
                                  const evaluation_options& options) {
  if (a_w.empty()) throw std::invalid_argument("cannot evaluate an empty signal");
  channel_accumulator acc(fs_hz, weighting::none, options);
  for (double v : a_w) acc.add(v);
  return acc.result();
}

channel_metrics evaluate_channel(std::span<const double> acc, double fs_hz, weighting w,
                                 const evaluation_options& options) {
  if (acc.empty()) throw std::invalid_argument("cannot evaluate an empty signal");
  for (std::size_t i = 0; i < acc.size(); ++i)
    if (!std::isfinite(acc[i]))
      throw std::invalid_argument("sample " + std::to_string(i) + " is not a finite number");
  channel_accumulator channel(fs_hz, w, options);
  for (double v : acc) channel.add(v);
  return channel.result();
}

}  // namespace busride::evaluator
