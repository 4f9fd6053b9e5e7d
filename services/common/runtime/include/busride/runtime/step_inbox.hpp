#pragma once
// Step-indexed input buffer: samples are kept by (key, k) — key is the seat or any other instance
// key of a topic — so a component consumes exactly the sample of the step it integrates, never
// "whatever arrived last" (docs/time-and-lockstep.md#step-indexed-inputs). Samples may arrive in
// any order and ahead of time.
//
// Storage (issue 25: no heap allocation on the step path after warm-up): each key has a ring of
// slots indexed by k, and a slot's value is assigned over the one it held. A new ring's slots
// all start as copies of the first sample put, so each already has its vectors' and strings'
// storage: from then on putting, finding and releasing allocate nothing, as long as the steps
// kept at once fit the ring (256: a sink's slack, a road's lead and a batch together; it doubles
// when they do not). A key is looked up by comparing its text: a topic has a few keys (seats),
// and nothing is built to look one up.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "busride/common/time.hpp"

namespace busride::runtime {

// Step index of the probe samples that prove a data path before a run starts (see lockstep.hpp).
inline constexpr common::step_index probe_step = -1;

template <class T>
class step_inbox {
 public:
  // Stores a sample. A second sample for the same (key, k) with a different value is a protocol
  // error (two writers claim one seat and step): throws std::runtime_error. An identical duplicate
  // is ignored. Samples of steps already consumed (below the floor) are dropped.
  void put(std::string_view key, common::step_index k, const T& sample) {
    if (k < floor_) return;
    auto& l = lane_for(key, sample);
    for (;;) {
      auto& s = l.ring[index(l, k)];
      if (s.k == k) {
        if (!(s.value == sample))
          throw std::runtime_error("two different samples for '" + std::string(key) + "' at step " +
                                   std::to_string(k));
        return;
      }
      if (s.k == empty) {
        s.k = k;
        s.value = sample;
        ++count_;
        return;
      }
      grow(l, sample);  // the slot holds a step a ring's length away: make room for both
    }
  }
  bool has(std::string_view key, common::step_index k) const { return find(key, k) != nullptr; }
  const T* find(std::string_view key, common::step_index k) const {
    const lane* l = lane_of(key);
    if (!l || l->ring.empty() || k < floor_) return nullptr;
    const auto& s = l->ring[index(*l, k)];
    return s.k == k ? &s.value : nullptr;
  }
  const T& at(std::string_view key, common::step_index k) const {
    const T* p = find(key, k);
    if (!p)
      throw std::logic_error("no sample for '" + std::string(key) + "' at step " +
                             std::to_string(k));
    return *p;
  }
  // Forgets every sample of steps before k (they were consumed); later arrivals for them drop.
  void release_before(common::step_index k) {
    if (k <= floor_) return;
    for (auto& l : lanes_) {
      const auto n = static_cast<common::step_index>(l.ring.size());
      if (k - floor_ >= n) {
        for (auto& s : l.ring)
          if (s.k != empty && s.k < k) s.k = empty, --count_;
      } else {
        // Every sample kept is at or above the old floor: the ones to forget are its next steps.
        for (auto j = floor_; j < k; ++j)
          if (auto& s = l.ring[index(l, j)]; s.k == j) s.k = empty, --count_;
      }
    }
    floor_ = k;
  }
  std::size_t size() const { return count_; }

 private:
  static constexpr common::step_index empty = INT64_MIN;
  static constexpr std::size_t first_ring = 256;  // steps kept at once per key before it grows
  struct slot {
    common::step_index k = empty;
    T value{};
  };
  struct lane {
    std::string key;
    std::vector<slot> ring;  // a power of two long
  };
  static std::size_t index(const lane& l, common::step_index k) {
    return static_cast<std::size_t>(static_cast<std::uint64_t>(k) & (l.ring.size() - 1));
  }
  // The lane of `key`, or lanes_.size() when it has none.
  std::size_t lane_index(std::string_view key) const {
    if (hint_ < lanes_.size() && lanes_[hint_].key == key) return hint_;
    for (std::size_t i = 0; i < lanes_.size(); ++i)
      if (lanes_[i].key == key) return hint_ = i;
    return lanes_.size();
  }
  const lane* lane_of(std::string_view key) const {
    const auto i = lane_index(key);
    return i < lanes_.size() ? &lanes_[i] : nullptr;
  }
  lane& lane_for(std::string_view key, const T& like) {
    if (const auto i = lane_index(key); i < lanes_.size()) return lanes_[i];
    lanes_.push_back({std::string(key), std::vector<slot>(first_ring, slot{empty, like})});
    hint_ = lanes_.size() - 1;
    return lanes_.back();
  }
  // Twice as long, each kept sample moved to its slot in the longer ring, the others like `like`.
  void grow(lane& l, const T& like) {
    std::vector<slot> longer(2 * l.ring.size(), slot{empty, like});
    l.ring.swap(longer);
    for (auto& s : longer)
      if (s.k != empty) l.ring[index(l, s.k)] = std::move(s);
  }

  std::vector<lane> lanes_;
  mutable std::size_t hint_ = 0;  // the lane found last: the next look-up is often the same key
  std::size_t count_ = 0;
  common::step_index floor_ = probe_step;
};

}  // namespace busride::runtime
