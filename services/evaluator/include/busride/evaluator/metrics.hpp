#pragma once
// ISO 2631-1:1997 metrics on a sampled acceleration signal (m/s^2): weighted r.m.s. a_w (6.1),
// running r.m.s. and MTVV (6.3.1, linear and exponential integration, tau = 1 s), VDV (6.3.2),
// crest factor (6.2.1), vector sums (6.5), Annex C comfort bands, Annex B health guidance
// caution zone, and the daily exposure A(8) / VDV against Directive 2002/44/EC.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "busride/evaluator/weighting.hpp"

namespace busride::evaluator {

struct evaluation_options {
  double tau_s = 1.0;  // running r.m.s. integration time (ISO 2631-1 recommends 1 s)
  // Daily exposure duration in hours for A(8), VDV exposure and the health caution zone;
  // unset = no exposure assessment.
  std::optional<double> exposure_h;
  // Axis multiplying factor k for the health assessment of this channel (ISO 2631-1 7.2.3:
  // 1.4 for x and y on the seat, 1 for z). Used for A(8) and the caution zone.
  double health_k = 1.0;
  // Settle the weighting filter on the first sample (weighting_filter::settle) so an offset such
  // as gravity does not add a start-up transient; false = filter starts at rest (ISO 8041 tests
  // start from zero, where both agree).
  bool settle_on_first_sample = true;
};

enum class zone { below, within, above };  // relative to a caution zone or action/limit values
std::string_view to_string(zone z);

struct exposure_assessment {
  double hours = 0;
  double a8 = 0;            // k·a_w·sqrt(T/8 h), m/s^2
  double vdv_exposure = 0;  // k·VDV·(T/T_measured)^(1/4), m/s^1.75
  // Directive 2002/44/EC: A(8) action 0.5, limit 1.15 m/s^2; VDV action 9.1, limit 21 m/s^1.75.
  // below = under the action value, within = action to limit, above = over the limit value.
  zone eu_a8 = zone::below;
  zone eu_vdv = zone::below;
  // ISO 2631-1 Annex B.3.1, Formula B.1 zone for k·a_w at this daily duration.
  zone health_caution = zone::below;
  double caution_lower = 0, caution_upper = 0;  // m/s^2 at this duration
};

struct channel_metrics {
  weighting w = weighting::none;
  double fs_hz = 0;
  double duration_s = 0;
  double a_w = 0;               // weighted r.m.s. over the whole record, m/s^2
  double vdv = 0;               // (∫ a_w^4 dt)^(1/4), m/s^1.75
  double mtvv = 0;              // max running r.m.s., linear integration, m/s^2
  double mtvv_exponential = 0;  // max running r.m.s., exponential integration, m/s^2
  double peak = 0;              // max |a_w(t)|, m/s^2
  double crest_factor = 0;      // peak / a_w (0 when a_w is 0)
  double mtvv_ratio = 0;        // MTVV / a_w: > 1.5 means the basic method underestimates
  double vdv_ratio = 0;         // VDV / (a_w T^(1/4)): > 1.75 likewise (ISO 2631-1 6.3.3)
  std::vector<std::string> comfort_bands;  // Annex C, every band a_w falls in
  std::optional<exposure_assessment> exposure;
};

// Weighted r.m.s., VDV and so on for one channel. acc is unweighted acceleration in m/s^2; it is
// weighted here (the filter settled on the first sample unless the options say otherwise). Throws
// std::invalid_argument for an empty signal, a non-finite sample, or a sample rate the weighting
// does not support.
channel_metrics evaluate_channel(std::span<const double> acc, double fs_hz, weighting w,
                                 const evaluation_options& options = {});

// The same figures accumulated sample by sample, in memory that does not depend on the record's
// length (one τ-long window for the linear running r.m.s.): for an 8-hour exposure or a run that
// streams its samples. evaluate_channel is this accumulator fed with the whole record, so both
// give identical values.
class channel_accumulator {
 public:
  // Throws std::invalid_argument for a sample rate the weighting does not support or tau <= 0.
  channel_accumulator(double fs_hz, weighting w, const evaluation_options& options = {});
  // Throws std::invalid_argument naming the sample's index when it is not a finite number.
  void add(double acc);
  std::size_t samples() const { return count_; }
  // r.m.s. of the unweighted samples (rms() of the record).
  double unweighted_rms() const;
  // Throws std::invalid_argument when no sample was added.
  channel_metrics result() const;
  // What add() has accumulated (sums, filter memory, running window), and back: an exported
  // FMU saves and restores a running rating. restore() takes what save() gave for an accumulator
  // of the same rate, weighting and options; throws std::invalid_argument for another length.
  std::vector<long double> save() const;
  void restore(std::span<const long double> state);

 private:
  double fs_hz_;
  weighting w_;
  evaluation_options options_;
  std::optional<weighting_filter> filter_;  // none for weighting::none
  std::size_t count_ = 0;
  long double raw_sum2_ = 0, sum2_ = 0, sum4_ = 0;
  double peak_ = 0;
  // Linear running r.m.s.: prefix sums of a_w² with the last `window` of them kept in a ring.
  std::vector<long double> prefix_ring_;
  long double prefix_ = 0;
  double mtvv_ = 0;
  // Exponential running mean square.
  double alpha_ = 0, exp_mean_square_ = 0, mtvv_exponential_ = 0;
};

// Metrics of an already weighted signal (same definitions, no filtering).
channel_metrics evaluate_weighted(std::span<const double> a_w, double fs_hz,
                                  const evaluation_options& options = {});

double rms(std::span<const double> x);
double vdv(std::span<const double> a_w, double fs_hz);
// Running r.m.s. at every sample; the signal is taken as zero before its start.
std::vector<double> running_rms_linear(std::span<const double> a_w, double fs_hz, double tau_s);
std::vector<double> running_rms_exponential(std::span<const double> a_w, double fs_hz,
                                            double tau_s);

// Annex C: < 0.315 not uncomfortable; 0.315-0.63 a little; 0.5-1 fairly; 0.8-1.6 uncomfortable;
// 1.25-2.5 very; > 2 extremely uncomfortable. Bands overlap: every band containing a_v is
// returned (lower edge inclusive, upper edge exclusive), mildest first.
std::vector<std::string> comfort_bands(double a_v);

// ISO 2631-1 §6.2 / 6.3: the basic method (a_w) may underestimate a shock-like record, and VDV
// and MTVV are to be reported beside it, when the crest factor exceeds 9, MTVV / a_w exceeds 1.5
// or VDV / (a_w·T^¼) exceeds 1.75. The reasons that hold, in that order, each with its figure
// (e.g. "crest factor 11.2 > 9"); empty for a record the basic method describes. a_w ≤ 0 or a
// non-positive duration gives none.
std::vector<std::string> shock_reasons(double a_w, double vdv, double mtvv, double crest_factor,
                                       double duration_s);

// ISO 2631-1 6.5, Formula 10: sqrt((kx awx)^2 + (ky awy)^2 + (kz awz)^2).
struct axis_factors {
  double kx = 1, ky = 1, kz = 1;
};
inline constexpr axis_factors comfort_seat_factors{1.0, 1.0, 1.0};  // 8.2.3, seat surface
inline constexpr axis_factors health_seat_factors{1.4, 1.4, 1.0};   // 7.2.3, seat surface
double vector_sum(double awx, double awy, double awz, axis_factors k);

// Annex B.3.1, Formula B.1 (a_w·T^(1/2) constant): the caution zone read from Figure B.1 spans
// 0.45 to 0.9 m/s^2 at 8 h (literature quotes 0.43-0.86 to 0.47-0.93 for the same figure), scaled
// by sqrt(8 h / T). Throws std::invalid_argument for a non-positive or non-finite duration.
std::pair<double, double> health_caution_zone(double hours);
exposure_assessment assess_exposure(double k_a_w, double k_vdv, double measured_s, double hours);

inline constexpr double eu_a8_action = 0.5, eu_a8_limit = 1.15;    // m/s^2
inline constexpr double eu_vdv_action = 9.1, eu_vdv_limit = 21.0;  // m/s^1.75

}  // namespace busride::evaluator
