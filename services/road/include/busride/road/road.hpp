#pragma once
// Road profiles as functions of distance s (m) and the sampler that turns them into wheel
// inputs (elevation and elevation rate at every tyre contact). No DDS here.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "busride/common/time.hpp"

namespace busride::config {
class Road;
}

namespace busride::road {

inline constexpr int left_track = 0;
inline constexpr int right_track = 1;

// A tyre contact relative to the CG: x forward, y left (y > 0 runs on the left track).
struct contact {
  std::string name;
  double x_m = 0.0;
  double y_m = 0.0;
};

// One track's profile z(s) with its analytic slope dz/ds.
class profile {
 public:
  virtual ~profile() = default;
  virtual double elevation(double s_m) const = 0;
  virtual double slope(double s_m) const = 0;
  // Both at once; sums override it to share the work.
  virtual void evaluate(double s_m, double& z_m, double& slope) const {
    z_m = elevation(s_m);
    slope = this->slope(s_m);
  }
};

class flat_profile final : public profile {
 public:
  double elevation(double) const override { return 0.0; }
  double slope(double) const override { return 0.0; }
};

// z = H/2·(1 − cos(2π(s − x0)/L)) on [x0, x0 + L], 0 elsewhere (full-cosine speed hump).
class cosine_bump_profile final : public profile {
 public:
  cosine_bump_profile(double height_m, double length_m, double start_m);
  double elevation(double s_m) const override;
  double slope(double s_m) const override;

 private:
  double height_m_, length_m_, start_m_;
};

// z = H·sin(π(s − x0)/L) on [x0, x0 + L], 0 elsewhere (half-sine pulse). The slope is
// discontinuous at both edges; at s = x0 and s = x0 + L the inside value is returned.
class half_sine_bump_profile final : public profile {
 public:
  half_sine_bump_profile(double height_m, double length_m, double start_m);
  double elevation(double s_m) const override;
  double slope(double s_m) const override;

 private:
  double height_m_, length_m_, start_m_;
};

// z = Σ a_i·cos(2π n_i s + φ_i): sine waviness, sums of sines and ISO 8608 synthesis.
struct cosine_term {
  double amplitude_m;
  double frequency_cpm;  // spatial frequency n (cycle/m)
  double phase_rad;
};

class cosine_sum_profile final : public profile {
 public:
  explicit cosine_sum_profile(std::vector<cosine_term> terms);
  double elevation(double s_m) const override;
  double slope(double s_m) const override;
  void evaluate(double s_m, double& z_m, double& slope) const override;
  const std::vector<cosine_term>& terms() const { return terms_; }
  // Σ a_i²/2: the variance of the profile over an infinitely long road.
  double variance() const;

 private:
  std::vector<cosine_term> terms_;
};

// Fast path for long sums: the sum is tabulated on demand in chunks of nodes `step_m` apart
// (built by phasor rotation, exact at each chunk start) and evaluated by cubic Hermite
// interpolation of (z, dz/ds). Relative error ≈ (2π n step)^4/384 for a term of frequency n.
// Thread-safe (chunks are cached under a mutex).
class tabulated_profile final : public profile {
 public:
  tabulated_profile(std::shared_ptr<const cosine_sum_profile> exact, double step_m);
  ~tabulated_profile() override;
  double elevation(double s_m) const override;
  double slope(double s_m) const override;
  void evaluate(double s_m, double& z_m, double& slope) const override;
  double step_m() const { return step_m_; }
  const cosine_sum_profile& exact() const { return *exact_; }

 private:
  struct cache;
  std::shared_ptr<const cosine_sum_profile> exact_;
  double step_m_;
  std::unique_ptr<cache> cache_;
};

// ISO 8608 (classes 'A'..'H'): Gd(n0) = 16·4^i × 1e−6 m³, n0 = 0.1 cycle/m.
inline constexpr double iso8608_n0_cpm = 0.1;
double iso8608_gd0(char road_class);                // throws std::invalid_argument
double iso8608_psd(char road_class, double n_cpm);  // Gd(n) = Gd(n0)·(n/n0)^−2, m³
double iso8608_variance(char road_class, double n1_cpm, double n2_cpm);  // Gd(n0)·n0²(1/n1 − 1/n2)
// `terms` equal bins over [n1, n2], n_i the geometric bin centre, a_i = √(2·Gd(n_i)·Δn_i),
// phases uniform in [0, 2π) from `seed` (reproducible on every platform).
std::vector<cosine_term> iso8608_terms(char road_class, double n1_cpm, double n2_cpm, int terms,
                                       std::uint64_t seed);

// The road: a left (track 0) and a right (track 1) profile.
class road_model {
 public:
  // Validates `config`; errors are common::input_error naming `where` and the field.
  static road_model from_config(const config::Road& config, const std::string& where);

  road_model(std::shared_ptr<const profile> left, std::shared_ptr<const profile> right,
             std::string name = {});
  ~road_model();
  road_model(const road_model&);
  road_model& operator=(const road_model&);
  road_model(road_model&&) noexcept;
  road_model& operator=(road_model&&) noexcept;

  double elevation(int track, double s_m) const;  // track 0 left, 1 right
  double slope(int track, double s_m) const;
  void evaluate(int track, double s_m, double& z_m, double& slope) const;
  const profile& track(int track) const;
  const std::string& name() const { return name_; }

  // A bump placed by lead-in is at s = lead_in_m (front contact at s = 0). anchored() returns
  // the road with that bump at front_contact_s_m + lead_in_m; any other road is returned as is.
  bool has_lead_in() const { return lead_in_m_.has_value(); }
  road_model anchored(double front_contact_s_m) const;

 private:
  std::array<std::shared_ptr<const profile>, 2> tracks_;
  std::string name_;
  std::optional<double> lead_in_m_;
  std::unique_ptr<config::Road> config_;  // kept to re-anchor a lead-in bump
};

// Load a text-format (or .json) Road file; errors name file, line and field.
road_model load_road(const std::filesystem::path& path);
// Validate a Road message; `locate(field, occurrence)` turns a field name (its n-th
// occurrence, for repeated messages) into "file:line:col". Throws common::input_error.
using field_locator = std::function<std::string(const std::string& field, int occurrence)>;
void validate_road(const config::Road& config, const field_locator& locate);

// Wheel inputs at every contact: contact c is at road coordinate s = start + v·t + x_c on the
// left track if y_c > 0, the right one if y_c < 0; elevation rate = slope·v.
class wheel_input_sampler {
 public:
  wheel_input_sampler(const road_model& road, std::vector<contact> contacts, double speed_mps,
                      double start_s_m = 0.0);
  void sample(common::time_ns t, Eigen::Ref<Eigen::VectorXd> elevation_m,
              Eigen::Ref<Eigen::VectorXd> rate_mps) const;
  double contact_s(std::size_t index, common::time_ns t) const;
  int contact_track(std::size_t index) const { return tracks_.at(index); }
  std::size_t size() const { return contacts_.size(); }
  const std::vector<contact>& contacts() const { return contacts_; }
  double speed_mps() const { return speed_mps_; }
  const road_model& road() const { return road_; }

 private:
  road_model road_;
  std::vector<contact> contacts_;
  std::vector<int> tracks_;
  double speed_mps_;
  double start_s_m_;
};

}  // namespace busride::road
