#pragma once
// When the orchestrator grants steps and when a component reports them
// (docs/time-and-lockstep.md#grants).
//
// The grant g means: steps 0..g may be published. The orchestrator keeps g = min(done) + W, where
// done is the last step every component reported, capped at the last step of the run: W = 1 is
// strict lockstep (one step in flight), W > 1 lets a one-way chain pipeline W steps. Reports and
// grants are thinned to every `stride` steps (W/2: at W = 16, 10 % fewer µs per step than W/4 on
// a mixed-vendor chain, issue 9) so their cost does not grow with W; a component
// always reports when it reaches its grant, so the minimum always reaches g and the next grant
// follows: no deadlock as long as every component can reach g from its inputs.
#include <optional>

#include "busride/common/time.hpp"

namespace busride::runtime {

class grant_policy {
 public:
  // window ≥ 1 (else std::invalid_argument); last_step ≥ 0 is the final step index of the run.
  grant_policy(int window, common::step_index last_step);

  int window() const { return window_; }
  int stride() const { return stride_; }
  common::step_index last_step() const { return last_step_; }

  // The grant to publish after the minimum reported step became `min_done` (−1: nothing yet),
  // with `current` granted so far (−1: nothing yet); nullopt when no new grant is due.
  std::optional<common::step_index> next_grant(common::step_index min_done,
                                               common::step_index current) const;
  // Whether a component that just completed step k under grant `granted` reports it.
  bool should_report(common::step_index k, common::step_index granted) const;
  // Whether grant `next` also goes to the sources that lead the grant (lead_grant topic), which
  // last got `last_lead` (−1: none yet): the first, the last step's, and one at least every
  // `stride` steps. A source that leads by two strides or more then always holds the step after
  // the grant (it may publish up to last_lead + lead > next + stride).
  static bool lead_grant_due(common::step_index next, common::step_index last_lead,
                             common::step_index last_step, common::step_index stride);

 private:
  int window_;
  int stride_;
  common::step_index last_step_;
};

}  // namespace busride::runtime
