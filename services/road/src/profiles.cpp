#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <vector>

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
// axle a wheelbase apart). The cache holds at most this many and evicts the one farthest from
// the chunk asked for, so memory stays bounded (16 × 64 KiB per profile) however long the run;
// a chunk built again is bitwise the same (exact at its start, then the same rotations), so
// results do not depend on the cache.
constexpr std::size_t max_cached_chunks = 16;
}  // namespace

// Real time (issue 25): building a chunk costs 4097 × terms phasor rotations (17 ms for an ISO
// 8608 road at 1 kHz, once every 2.5 s at 60 km/h), which on demand is a stall of that length on
// the road's step. So while a contact is in chunk c, chunk c + 1 is built ahead a few nodes per
// evaluation, done by the time the contact is halfway through c: the same rotations in the same
// order, split across calls, so the table is bitwise the one built at once. Storage of evicted
// chunks is reused, so the step path allocates nothing once the cache is full.
struct tabulated_profile::cache {
  struct chunk {
    std::int64_t index = 0;
    Eigen::ArrayXd z, dz;
  };
  // A chunk being built: its phasors after the nodes done so far.
  struct build {
    std::shared_ptr<chunk> c;
    std::int64_t next = 0;  // next node to fill
    Eigen::ArrayXd re, im, rot_re, rot_im, amp, amp_w, next_re;
  };
  std::mutex mutex;
  std::vector<std::shared_ptr<const chunk>> chunks;  // at most max_cached_chunks
  std::vector<std::shared_ptr<chunk>> spare;         // evicted, no longer used by anyone
  std::optional<build> pending;

  const chunk* find(std::int64_t index) const {
    for (const auto& c : chunks)
      if (c->index == index) return c.get();
    return nullptr;
  }
  std::shared_ptr<const chunk> get(std::int64_t index) const {
    for (const auto& c : chunks)
      if (c->index == index) return c;
    return nullptr;
  }
  void start(const cosine_sum_profile& exact, double step_m, std::int64_t index) {
    const auto& terms = exact.terms();
    const auto n = static_cast<Eigen::Index>(terms.size());
    if (!pending) pending.emplace();
    auto& b = *pending;
    for (auto* a : {&b.re, &b.im, &b.rot_re, &b.rot_im, &b.amp, &b.amp_w, &b.next_re}) a->resize(n);
    const double s0 = static_cast<double>(index * nodes_per_chunk) * step_m;
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& t = terms[static_cast<std::size_t>(i)];
      const double w = two_pi * t.frequency_cpm;
      b.re(i) = std::cos(w * s0 + t.phase_rad);
      b.im(i) = std::sin(w * s0 + t.phase_rad);
      b.rot_re(i) = std::cos(w * step_m);
      b.rot_im(i) = std::sin(w * step_m);
      b.amp(i) = t.amplitude_m;
      b.amp_w(i) = t.amplitude_m * w;
    }
    if (!spare.empty()) {
      b.c = std::move(spare.back());
      spare.pop_back();
    } else {
      b.c = std::make_shared<chunk>();
      b.c->z.resize(nodes_per_chunk + 1);
      b.c->dz.resize(nodes_per_chunk + 1);
    }
    b.c->index = index;
    b.next = 0;
  }
  // Fills the pending chunk's nodes up to `until` (exclusive); files it when complete.
  void advance(std::int64_t until) {
    auto& b = *pending;
    for (; b.next < std::min(until, nodes_per_chunk + 1); ++b.next) {
      b.c->z(b.next) = (b.amp * b.re).sum();
      b.c->dz(b.next) = -(b.amp_w * b.im).sum();
      b.next_re = b.re * b.rot_re - b.im * b.rot_im;
      b.im = b.re * b.rot_im + b.im * b.rot_re;
      b.re = b.next_re;
    }
    if (b.next <= nodes_per_chunk) return;
    const auto index = b.c->index;
    if (chunks.size() >= max_cached_chunks) {
      // Evict the chunk farthest from the one just built; keep its storage if nobody holds it.
      auto far = std::max_element(chunks.begin(), chunks.end(), [&](const auto& x, const auto& y) {
        return std::abs(x->index - index) < std::abs(y->index - index);
      });
      if (far->use_count() == 1) spare.push_back(std::const_pointer_cast<chunk>(*far));
      chunks.erase(far);
    }
    chunks.push_back(std::move(b.c));
    b.c.reset();
  }
  bool building(std::int64_t index) const {
    return pending && pending->c && pending->c->index == index;
  }
};

tabulated_profile::tabulated_profile(std::shared_ptr<const cosine_sum_profile> exact, double step_m)
    : exact_(std::move(exact)), step_m_(step_m), cache_(std::make_unique<cache>()) {
  if (!exact_) throw std::invalid_argument("tabulated_profile needs a profile");
  if (!(step_m > 0.0) || !std::isfinite(step_m))
    throw std::invalid_argument("table step must be finite and > 0");
  cache_->chunks.reserve(max_cached_chunks);
  cache_->spare.reserve(max_cached_chunks + 1);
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
    auto& k = *cache_;
    c = k.get(chunk_index);
    if (!c) {  // not built ahead (the first chunk, or a jump): at once
      if (!k.building(chunk_index)) {
        if (k.pending && k.pending->c) k.spare.push_back(std::move(k.pending->c));
        k.start(*exact_, step_m_, chunk_index);
      }
      k.advance(nodes_per_chunk + 1);
      c = k.get(chunk_index);
    }
    // The next chunk ahead, done by the middle of this one.
    const auto ahead = chunk_index + 1;
    if (!k.find(ahead) && ahead <= 9e15 / nodes_per_chunk) {
      if (!k.building(ahead)) {
        if (k.pending && k.pending->c) k.spare.push_back(std::move(k.pending->c));
        k.start(*exact_, step_m_, ahead);
      }
      k.advance(std::min<std::int64_t>(nodes_per_chunk + 1, 2 * (local + 1) + 2));
    }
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
