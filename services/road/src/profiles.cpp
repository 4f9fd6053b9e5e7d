#include <Eigen/Core>
#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

#include "busride/road/road.hpp"

namespace busride::road {
namespace {
constexpr double two_pi = 2.0 * std::numbers::pi;
}

cosine_bump_profile::cosine_bump_profile(double height_m, double length_m, double start_m)
    : height_m_(height_m), length_m_(length_m), start_m_(start_m) {
  if (!(length_m > 0.0) || !std::isfinite(height_m) || !std::isfinite(start_m))
    throw std::invalid_argument("cosine bump needs finite height/start and length > 0");
}

double cosine_bump_profile::elevation(double s_m) const {
  const double u = s_m - start_m_;
  if (u < 0.0 || u > length_m_) return 0.0;
  return 0.5 * height_m_ * (1.0 - std::cos(two_pi * u / length_m_));
}

double cosine_bump_profile::slope(double s_m) const {
  const double u = s_m - start_m_;
  if (u < 0.0 || u > length_m_) return 0.0;
  return height_m_ * std::numbers::pi / length_m_ * std::sin(two_pi * u / length_m_);
}

half_sine_bump_profile::half_sine_bump_profile(double height_m, double length_m, double start_m)
    : height_m_(height_m), length_m_(length_m), start_m_(start_m) {
  if (!(length_m > 0.0) || !std::isfinite(height_m) || !std::isfinite(start_m))
    throw std::invalid_argument("half-sine bump needs finite height/start and length > 0");
}

double half_sine_bump_profile::elevation(double s_m) const {
  const double u = s_m - start_m_;
  if (u < 0.0 || u > length_m_) return 0.0;
  return height_m_ * std::sin(std::numbers::pi * u / length_m_);
}

double half_sine_bump_profile::slope(double s_m) const {
  const double u = s_m - start_m_;
  if (u < 0.0 || u > length_m_) return 0.0;
  return height_m_ * std::numbers::pi / length_m_ * std::cos(std::numbers::pi * u / length_m_);
}

cosine_sum_profile::cosine_sum_profile(std::vector<cosine_term> terms) : terms_(std::move(terms)) {
  for (const auto& t : terms_)
    if (!std::isfinite(t.amplitude_m) || !std::isfinite(t.frequency_cpm) ||
        !std::isfinite(t.phase_rad))
      throw std::invalid_argument("cosine sum term is not finite");
}

double cosine_sum_profile::elevation(double s_m) const {
  double z = 0.0;
  for (const auto& t : terms_)
    z += t.amplitude_m * std::cos(two_pi * t.frequency_cpm * s_m + t.phase_rad);
  return z;
}

double cosine_sum_profile::slope(double s_m) const {
  double dz = 0.0;
  for (const auto& t : terms_)
    dz -= t.amplitude_m * two_pi * t.frequency_cpm *
          std::sin(two_pi * t.frequency_cpm * s_m + t.phase_rad);
  return dz;
}

void cosine_sum_profile::evaluate(double s_m, double& z_m, double& slope) const {
  double z = 0.0, dz = 0.0;
  for (const auto& t : terms_) {
    const double w = two_pi * t.frequency_cpm;
    const double angle = w * s_m + t.phase_rad;
    z += t.amplitude_m * std::cos(angle);
    dz -= t.amplitude_m * w * std::sin(angle);
  }
  z_m = z;
  slope = dz;
}

double cosine_sum_profile::variance() const {
  double v = 0.0;
  for (const auto& t : terms_) v += 0.5 * t.amplitude_m * t.amplitude_m;
  return v;
}

// ---- tabulated fast path ----------------------------------------------------------------

namespace {
constexpr std::int64_t nodes_per_chunk = 4096;  // intervals per chunk; nodes 0..4096 inclusive
// A run moves along the road: its contacts need two or three chunks at a time (front and rear
// axle a wheelbase apart). The cache is cleared when it holds this many, so memory stays bounded
// (16 × 64 KiB per profile) however long the run; a chunk built again is bitwise the same
// (exact at its start, then the same rotations), so results do not depend on the cache.
constexpr std::size_t max_cached_chunks = 16;
}  // namespace

struct tabulated_profile::cache {
  struct chunk {
    Eigen::ArrayXd z, dz;
  };
  std::mutex mutex;
  std::unordered_map<std::int64_t, std::shared_ptr<const chunk>> chunks;
};

tabulated_profile::tabulated_profile(std::shared_ptr<const cosine_sum_profile> exact, double step_m)
    : exact_(std::move(exact)), step_m_(step_m), cache_(std::make_unique<cache>()) {
  if (!exact_) throw std::invalid_argument("tabulated_profile needs a profile");
  if (!(step_m > 0.0) || !std::isfinite(step_m))
    throw std::invalid_argument("table step must be finite and > 0");
}

tabulated_profile::~tabulated_profile() = default;

void tabulated_profile::evaluate(double s_m, double& z_m, double& slope) const {
  const double x = s_m / step_m_;
  const double node = std::floor(x);
  if (!std::isfinite(x) || std::abs(node) > 9e15) {
    exact_->evaluate(s_m, z_m, slope);
    return;
  }
  const auto global = static_cast<std::int64_t>(node);
  // Floor division so negative s maps to the chunk below.
  std::int64_t chunk_index = global / nodes_per_chunk;
  if (global % nodes_per_chunk != 0 && global < 0) --chunk_index;
  const std::int64_t local = global - chunk_index * nodes_per_chunk;

  std::shared_ptr<const cache::chunk> c;
  {
    std::lock_guard lock(cache_->mutex);
    auto it = cache_->chunks.find(chunk_index);
    if (it != cache_->chunks.end()) c = it->second;
  }
  if (!c) {
    // Build outside the lock: phasors rotated node by node, exact at the chunk start.
    const auto& terms = exact_->terms();
    const auto n = static_cast<Eigen::Index>(terms.size());
    Eigen::ArrayXd re(n), im(n), rot_re(n), rot_im(n), amp(n), amp_w(n);
    const double s0 = static_cast<double>(chunk_index * nodes_per_chunk) * step_m_;
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& t = terms[static_cast<std::size_t>(i)];
      const double w = two_pi * t.frequency_cpm;
      re(i) = std::cos(w * s0 + t.phase_rad);
      im(i) = std::sin(w * s0 + t.phase_rad);
      rot_re(i) = std::cos(w * step_m_);
      rot_im(i) = std::sin(w * step_m_);
      amp(i) = t.amplitude_m;
      amp_w(i) = t.amplitude_m * w;
    }
    auto built = std::make_shared<cache::chunk>();
    built->z.resize(nodes_per_chunk + 1);
    built->dz.resize(nodes_per_chunk + 1);
    for (std::int64_t j = 0; j <= nodes_per_chunk; ++j) {
      built->z(j) = (amp * re).sum();
      built->dz(j) = -(amp_w * im).sum();
      const Eigen::ArrayXd next_re = re * rot_re - im * rot_im;
      im = re * rot_im + im * rot_re;
      re = next_re;
    }
    std::lock_guard lock(cache_->mutex);
    if (cache_->chunks.size() >= max_cached_chunks) cache_->chunks.clear();
    c = cache_->chunks.emplace(chunk_index, std::move(built)).first->second;
  }

  // Cubic Hermite on [node, node + 1].
  const double t = x - node;
  const double z0 = c->z(local), z1 = c->z(local + 1);
  const double m0 = c->dz(local) * step_m_, m1 = c->dz(local + 1) * step_m_;
  const double t2 = t * t, t3 = t2 * t;
  z_m = (2 * t3 - 3 * t2 + 1) * z0 + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * z1 +
        (t3 - t2) * m1;
  slope = ((6 * t2 - 6 * t) * z0 + (3 * t2 - 4 * t + 1) * m0 + (-6 * t2 + 6 * t) * z1 +
           (3 * t2 - 2 * t) * m1) /
          step_m_;
}

double tabulated_profile::elevation(double s_m) const {
  double z, dz;
  evaluate(s_m, z, dz);
  return z;
}

double tabulated_profile::slope(double s_m) const {
  double z, dz;
  evaluate(s_m, z, dz);
  return dz;
}

}  // namespace busride::road
