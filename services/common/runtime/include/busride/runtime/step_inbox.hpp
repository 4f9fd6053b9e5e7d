#pragma once
// Step-indexed input buffer: samples are kept by (key, k) — key is the seat or any other instance
// key of a topic — so a component consumes exactly the sample of the step it integrates, never
// "whatever arrived last" (docs/time-and-lockstep.md#step-indexed-inputs). Samples may arrive in
// any order and ahead of time.
#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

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
  void put(const std::string& key, common::step_index k, T sample) {
    if (k < floor_) return;
    auto [it, inserted] = items_.try_emplace({key, k}, std::move(sample));
    if (!inserted && !(it->second == sample))
      throw std::runtime_error("two different samples for '" + key + "' at step " +
                               std::to_string(k));
  }
  bool has(const std::string& key, common::step_index k) const {
    return items_.count({key, k}) != 0;
  }
  const T* find(const std::string& key, common::step_index k) const {
    const auto it = items_.find({key, k});
    return it == items_.end() ? nullptr : &it->second;
  }
  const T& at(const std::string& key, common::step_index k) const {
    const T* p = find(key, k);
    if (!p) throw std::logic_error("no sample for '" + key + "' at step " + std::to_string(k));
    return *p;
  }
  // Forgets every sample of steps before k (they were consumed); later arrivals for them drop.
  void release_before(common::step_index k) {
    if (k <= floor_) return;
    floor_ = k;
    for (auto it = items_.begin(); it != items_.end();)
      it = it->first.second < k ? items_.erase(it) : std::next(it);
  }
  std::size_t size() const { return items_.size(); }

 private:
  std::map<std::pair<std::string, common::step_index>, T> items_;
  common::step_index floor_ = probe_step;
};

}  // namespace busride::runtime
