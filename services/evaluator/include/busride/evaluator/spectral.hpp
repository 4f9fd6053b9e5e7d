#pragma once
// Power spectral density by Welch's method and spectral peak picking.
#include <complex>
#include <cstddef>
#include <span>
#include <vector>

namespace busride::evaluator {

// In-place radix-2 FFT; the size must be a power of two (throws std::invalid_argument otherwise).
void fft(std::vector<std::complex<double>>& data);

struct welch_options {
  // Segment length in samples, a power of two; 0 = the largest power of two not above
  // min(n, 8 s · fs) (0.125 Hz resolution at most, enough for body modes near 1 Hz).
  std::size_t segment = 0;
  double overlap = 0.5;  // fraction of a segment, in [0, 1)
};

struct psd_result {
  std::vector<double> f_hz;  // 0 .. fs/2
  std::vector<double> psd;   // one-sided, (m/s^2)^2/Hz: ∫ psd df = variance of the signal
  std::size_t segments = 0;
  double resolution_hz = 0;
};

// Hann window, mean of each segment removed, one-sided density scaling. Throws
// std::invalid_argument when the signal is shorter than 8 samples or holds a non-finite value.
psd_result welch_psd(std::span<const double> x, double fs_hz, const welch_options& options = {});

struct spectral_peak {
  double f_hz;  // refined by a parabola through the peak bin and its neighbours
  double psd;   // value at the peak bin
};

// Local maxima of the PSD above min_fraction of its maximum, strongest first, at most `count`.
std::vector<spectral_peak> spectral_peaks(const psd_result& psd, std::size_t count = 5,
                                          double min_fraction = 0.01);

}  // namespace busride::evaluator
