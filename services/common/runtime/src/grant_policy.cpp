#include "busride/runtime/grant_policy.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace busride::runtime {

grant_policy::grant_policy(int window, common::step_index last_step)
    : window_(window), stride_(std::max(1, window / 2)), last_step_(last_step) {
  if (window < 1)
    throw std::invalid_argument("grant window must be at least 1, got " + std::to_string(window));
  if (last_step < 0)
    throw std::invalid_argument("last step must be non-negative, got " + std::to_string(last_step));
}

std::optional<common::step_index> grant_policy::next_grant(common::step_index min_done,
                                                           common::step_index current) const {
  const common::step_index target = std::min(min_done + window_, last_step_);
  if (target <= current) return std::nullopt;
  // Everyone is waiting at the grant, a full stride is free, or the run's end is in reach.
  if (min_done >= current || target - current >= stride_ || target == last_step_) return target;
  return std::nullopt;
}

bool grant_policy::lead_grant_due(common::step_index next, common::step_index last_lead,
                                  common::step_index last_step, common::step_index stride) {
  return last_lead < 0 || next == last_step || next - last_lead >= stride;
}

bool grant_policy::should_report(common::step_index k, common::step_index granted) const {
  return k >= granted || k == last_step_ || k % stride_ == 0;
}

}  // namespace busride::runtime
