#include "busride/evaluator/comparison.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "busride/evaluator/metrics.hpp"

namespace busride::evaluator {

std::vector<double> resample_linear(const sampled_signal& x, double fs_hz, double t0_s,
                                    std::size_t n) {
  if (x.samples.size() < 2 || !(x.fs_hz > 0) || !(fs_hz > 0))
    throw std::invalid_argument("resample_linear: need two samples and positive rates");
  std::vector<double> out(n);
  const double last = static_cast<double>(x.samples.size() - 1);
  for (std::size_t j = 0; j < n; ++j) {
    // In samples of x; a position within 1e-9 of a sample is that sample, so a signal already
    // on the grid comes back unchanged.
    double pos = (t0_s - x.t0_s) * x.fs_hz + static_cast<double>(j) * (x.fs_hz / fs_hz);
    if (const double near = std::round(pos); std::abs(pos - near) < 1e-9) pos = near;
    if (pos < -1e-6 || pos > last + 1e-6)
      throw std::invalid_argument("resample_linear: time " +
                                  std::to_string(t0_s + static_cast<double>(j) / fs_hz) +
                                  " s lies outside the signal");
    const double p = std::clamp(pos, 0.0, last);
    const auto i = std::min(static_cast<std::size_t>(p), x.samples.size() - 2);
    const double f = p - static_cast<double>(i);
    out[j] = f == 0.0 ? x.samples[i] : x.samples[i] + f * (x.samples[i + 1] - x.samples[i]);
  }
  return out;
}

long best_lag(std::span<const double> reference, std::span<const double> model, long max_lag) {
  const long n = static_cast<long>(std::min(reference.size(), model.size()));
  if (max_lag < 0 || n - max_lag < 2)
    throw std::invalid_argument("best_lag: the search range leaves fewer than two samples");
  long best = 0;
  double best_r = -std::numeric_limits<double>::infinity();
  // Lags in order of size (0, -1, 1, -2, ...), a later one winning only by more than rounding:
  // of equally good lags (a periodic signal repeats) the smallest is taken.
  for (long step = 0; step <= 2 * max_lag; ++step) {
    const long lag = step % 2 == 0 ? step / 2 : -(step + 1) / 2;
    const long from = std::max(0L, -lag), to = std::min(n, n - lag);  // reference indices
    const auto ref =
        reference.subspan(static_cast<std::size_t>(from), static_cast<std::size_t>(to - from));
    const auto mod =
        model.subspan(static_cast<std::size_t>(from + lag), static_cast<std::size_t>(to - from));
    const double r = correlation(ref, mod);
    if (std::isfinite(r) && r > best_r + 1e-12) best_r = r, best = lag;
  }
  return best;
}

namespace {

struct grid {
  double rate_hz, start_s;
  std::size_t n;
};

grid common_grid(const sampled_signal& reference, const sampled_signal& model) {
  grid g{std::min(reference.fs_hz, model.fs_hz), std::max(reference.t0_s, model.t0_s), 0};
  auto end_of = [](const sampled_signal& s) {
    return s.t0_s + static_cast<double>(s.samples.size() - 1) / s.fs_hz;
  };
  const double end = std::min(end_of(reference), end_of(model));
  if (!(end > g.start_s)) throw std::invalid_argument("the two records do not overlap in time");
  g.n = static_cast<std::size_t>(std::floor((end - g.start_s) * g.rate_hz + 1e-9)) + 1;
  if (g.n < 2) throw std::invalid_argument("the two records overlap by fewer than two samples");
  return g;
}

// Keeps the overlap of reference[i] and model[i + lag].
void shift(std::vector<double>& ref, std::vector<double>& mod, long lag) {
  const long n = static_cast<long>(ref.size());
  const long from = std::max(0L, -lag), to = std::min(n, n - lag);
  ref = std::vector<double>(ref.begin() + from, ref.begin() + to);
  mod = std::vector<double>(mod.begin() + from + lag, mod.begin() + to + lag);
}

}  // namespace

std::pair<std::vector<double>, std::vector<double>> aligned_pair(const sampled_signal& reference,
                                                                 const sampled_signal& model,
                                                                 const pair_comparison& c) {
  const auto g = common_grid(reference, model);
  auto ref = resample_linear(reference, g.rate_hz, g.start_s, g.n);
  auto mod = resample_linear(model, g.rate_hz, g.start_s, g.n);
  shift(ref, mod, std::lround(c.offset_s * g.rate_hz));
  return {std::move(ref), std::move(mod)};
}

pair_comparison compare_signals(const sampled_signal& reference, const sampled_signal& model,
                                const compare_options& o) {
  pair_comparison out;
  out.w = o.w;
  const auto g = common_grid(reference, model);
  out.rate_hz = g.rate_hz;
  out.start_s = g.start_s;
  auto ref = resample_linear(reference, g.rate_hz, g.start_s, g.n);
  auto mod = resample_linear(model, g.rate_hz, g.start_s, g.n);
  if (o.align) {
    const long max_lag = std::min(static_cast<long>(std::lround(o.max_lag_s * g.rate_hz)),
                                  static_cast<long>(g.n) / 2);
    const long lag = best_lag(ref, mod, max_lag);
    out.offset_s = static_cast<double>(lag) / g.rate_hz;
    if (lag < 0) out.start_s -= out.offset_s;  // the compared reference starts later
    shift(ref, mod, lag);
  }
  out.samples = ref.size();
  out.errors = compare_series(mod, ref);
  double ape = 0, ss_res = 0, ss_tot = 0, mean = 0;
  std::size_t used = 0;
  for (double v : ref) mean += v;
  mean /= static_cast<double>(ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if (mod[i] != 0.0) ape += std::abs((ref[i] - mod[i]) / mod[i]), ++used;
    ss_res += (ref[i] - mod[i]) * (ref[i] - mod[i]);
    ss_tot += (ref[i] - mean) * (ref[i] - mean);
  }
  out.mape_study_percent =
      used ? 100.0 * ape / static_cast<double>(used) : std::numeric_limits<double>::quiet_NaN();
  out.r2 = ss_tot > 0 ? 1.0 - ss_res / ss_tot : std::numeric_limits<double>::quiet_NaN();
  const auto rm = evaluate_channel(ref, out.rate_hz, o.w);
  const auto mm = evaluate_channel(mod, out.rate_hz, o.w);
  out.reference_a_w = rm.a_w;
  out.model_a_w = mm.a_w;
  out.reference_vdv = rm.vdv;
  out.model_vdv = mm.vdv;
  return out;
}

}  // namespace busride::evaluator
