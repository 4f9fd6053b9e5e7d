#include "busride/evaluator/spectral.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace busride::evaluator {

void fft(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  if (n == 0 || (n & (n - 1)) != 0)
    throw std::invalid_argument("fft: size " + std::to_string(n) + " is not a power of two");
  for (std::size_t i = 1, j = 0; i < n; ++i) {  // bit reversal
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double ang = -2.0 * std::numbers::pi / static_cast<double>(len);
    for (std::size_t i = 0; i < n; i += len)
      for (std::size_t k = 0; k < len / 2; ++k) {
        // Twiddles from the angle directly (not by repeated multiplication) to keep accuracy.
        const std::complex<double> w = std::polar(1.0, ang * static_cast<double>(k));
        const std::complex<double> u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
      }
  }
}

psd_result welch_psd(std::span<const double> x, double fs_hz, const welch_options& options) {
  if (x.size() < 8) throw std::invalid_argument("welch_psd: need at least 8 samples");
  if (!(fs_hz > 0.0)) throw std::invalid_argument("welch_psd: sample rate must be positive");
  if (!(options.overlap >= 0.0 && options.overlap < 1.0))
    throw std::invalid_argument("welch_psd: overlap must be in [0, 1)");
  for (double v : x)
    if (!std::isfinite(v)) throw std::invalid_argument("welch_psd: non-finite sample");
  std::size_t seg = options.segment;
  if (seg == 0) {
    const double cap = std::min(static_cast<double>(x.size()), 8.0 * fs_hz);
    seg = 8;
    while (static_cast<double>(seg * 2) <= cap) seg *= 2;
  }
  if ((seg & (seg - 1)) != 0 || seg < 8 || seg > x.size())
    throw std::invalid_argument("welch_psd: segment must be a power of two in [8, n]");
  const auto step = std::max<std::size_t>(
      1,
      static_cast<std::size_t>(std::llround(static_cast<double>(seg) * (1.0 - options.overlap))));
  std::vector<double> window(seg);
  double wsum2 = 0;
  for (std::size_t i = 0; i < seg; ++i) {
    // Periodic Hann window (exact for overlap 0.5).
    window[i] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) /
                                     static_cast<double>(seg));
    wsum2 += window[i] * window[i];
  }
  psd_result r;
  const std::size_t bins = seg / 2 + 1;
  r.psd.assign(bins, 0.0);
  r.resolution_hz = fs_hz / static_cast<double>(seg);
  std::vector<std::complex<double>> buf(seg);
  for (std::size_t start = 0; start + seg <= x.size(); start += step) {
    double mean = 0;
    for (std::size_t i = 0; i < seg; ++i) mean += x[start + i];
    mean /= static_cast<double>(seg);
    for (std::size_t i = 0; i < seg; ++i) buf[i] = (x[start + i] - mean) * window[i];
    fft(buf);
    for (std::size_t k = 0; k < bins; ++k) r.psd[k] += std::norm(buf[k]);
    ++r.segments;
  }
  const double scale = 1.0 / (fs_hz * wsum2 * static_cast<double>(r.segments));
  r.f_hz.resize(bins);
  for (std::size_t k = 0; k < bins; ++k) {
    const bool edge = k == 0 || k == bins - 1;  // DC and Nyquist are not folded
    r.psd[k] *= scale * (edge ? 1.0 : 2.0);
    r.f_hz[k] = static_cast<double>(k) * r.resolution_hz;
  }
  return r;
}

std::vector<spectral_peak> spectral_peaks(const psd_result& p, std::size_t count,
                                          double min_fraction) {
  std::vector<spectral_peak> peaks;
  if (p.psd.size() < 3) return peaks;
  const double top = *std::max_element(p.psd.begin(), p.psd.end());
  for (std::size_t k = 1; k + 1 < p.psd.size(); ++k) {
    const double y0 = p.psd[k - 1], y1 = p.psd[k], y2 = p.psd[k + 1];
    if (!(y1 > y0 && y1 >= y2) || y1 < min_fraction * top) continue;
    const double den = y0 - 2.0 * y1 + y2;
    const double delta = den != 0.0 ? 0.5 * (y0 - y2) / den : 0.0;
    peaks.push_back({p.f_hz[k] + delta * p.resolution_hz, y1});
  }
  std::sort(peaks.begin(), peaks.end(), [](const auto& a, const auto& b) { return a.psd > b.psd; });
  if (peaks.size() > count) peaks.resize(count);
  return peaks;
}

}  // namespace busride::evaluator
