#pragma once
// ISO 2631-1:1997 frequency weightings (Annex A; ISO 8041-1 Formulae 1-5) as analytic transfer
// functions and as digital filters.
//
// Digital design (why not plain bilinear): the bilinear transform compresses frequency near
// Nyquist, so at fs = 1 kHz a bilinear Wk is ~1-2 % off at 80 Hz. Here every analog second-order
// section keeps its poles exactly (matched z = e^{pT}) and its numerator is fitted so that the
// digital |H|^2 matches the analog |H|^2 in least squares (relative error) on a log grid from
// 0.01 Hz to 0.49 fs (full weight to 100 Hz, weight 0.03 above); the numerator is then factorised
// to minimum phase. The result follows the analog phase up to a time shift of about one sample
// (it runs one sample ahead), which no metric here (r.m.s., VDV, MTVV, peak) can see.
//
// Supported sample rates: 250 Hz to 10 kHz. Measured accuracy against the analytic |H| at every
// one-third-octave centre from 0.1 Hz to 80 Hz (tests/evaluator/test_weighting.cpp):
//   fs >= 500 Hz: within 0.15 % (tested against 0.25 %; the acceptance bound is 0.5 %);
//   fs = 250 Hz: within 1.3 % (tested against 2 %), within 0.5 % up to 25 Hz (tested 0.6 %).
// Above 80 Hz (outside the ISO 2631-1 range, weights below 0.14) up to min(400 Hz, 0.45 fs):
// within 6 % for fs >= 1 kHz, within 0.5 % at 10 kHz.
#include <complex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace busride::evaluator {

enum class weighting {
  none,           // unweighted (still a valid "weighting" for raw r.m.s.)
  band_limiting,  // Hh·Hl only (0.4 Hz high-pass, 100 Hz low-pass): ISO 8041-1 reference row
  wk,             // vertical, seat surface / feet (health, comfort)
  wd,             // horizontal x, y
  wc,             // seat back x
  we,             // rotational
  wb,             // BS 6841:1987 vertical, seat (British practice in place of Wk)
};

inline constexpr double min_sample_rate_hz = 250.0;
inline constexpr double max_sample_rate_hz = 10000.0;

std::string_view to_string(weighting w);
// Accepts "none", "band", "wk", "wd", "wc", "we", "wb" (case-insensitive); nullopt otherwise.
std::optional<weighting> parse_weighting(std::string_view text);

// Parameters of ISO 2631-1 Table A.2 (f in Hz); f3 = 0 means "no zero" (Ht numerator 1),
// f4 = 0 means no transition section, f5 = 0 means no upward step.
// k: the overall gain of ISO 8041-1's form (1 for every ISO 2631-1 weighting; BS 6841's Wb has
// 1.024, its own K = 0.4 times (f6/f5)², as BS 6841 normalises the upward step to 1 at 0 Hz).
struct weighting_parameters {
  double f1 = 0, f2 = 0, f3 = 0, f4 = 0, q4 = 0, f5 = 0, q5 = 0, f6 = 0, q6 = 0;
  double k = 1;
};
weighting_parameters parameters(weighting w);

// Analytic H(j·2πf) of the standard.
std::complex<double> analytic_response(weighting w, double f_hz);

// One digital second-order section, y = (b0 + b1 z^-1 + b2 z^-2)/(1 + a1 z^-1 + a2 z^-2) x.
struct biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
};

// A weighting filter for one sample rate: a cascade of biquads run in transposed direct form II.
class weighting_filter {
 public:
  // Throws std::invalid_argument when fs_hz is outside [min_sample_rate_hz, max_sample_rate_hz].
  weighting_filter(weighting w, double fs_hz);

  double process(double x);
  void filter(std::span<const double> in, std::span<double> out);
  void reset();
  // Put the filter in the steady state for an input held at x0 forever before: a record that
  // starts on an offset (gravity in a z accelerometer, a sensor bias) then does not ring the
  // 0.4 Hz high-pass, which would otherwise add a long transient to a_w, VDV and MTVV.
  void settle(double x0);

  // Frequency response of the digital filter at f_hz.
  std::complex<double> response(double f_hz) const;
  weighting kind() const { return kind_; }
  double sample_rate_hz() const { return fs_; }
  const std::vector<biquad>& sections() const { return sections_; }
  // The sections' memory (two values each), and back (throws std::invalid_argument for another
  // length): a filter saved and restored mid-signal.
  std::span<const double> memory() const { return state_; }
  void set_memory(std::span<const double> memory);

 private:
  weighting kind_;
  double fs_;
  std::vector<biquad> sections_;
  std::vector<double> state_;  // two per section
};

// Convenience: weight a whole signal. By default the filter is first settled on the first sample
// (see weighting_filter::settle); settle = false starts it at rest.
std::vector<double> apply_weighting(std::span<const double> signal, double fs_hz, weighting w,
                                    bool settle = true);

}  // namespace busride::evaluator
