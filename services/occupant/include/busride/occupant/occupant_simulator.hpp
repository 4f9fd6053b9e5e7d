#pragma once
// One seat: integrates an occupant model between communication points, driven by the floor
// motion at the seat mount (first-order hold over each interval, docs/time-and-lockstep.md).
#include <Eigen/Dense>

#include <optional>
#include <string>
#include <vector>

#include "busride/common/time.hpp"
#include "busride/linear/linear_system.hpp"
#include "busride/occupant/occupant_model.hpp"

namespace busride::occupant {

class occupant_simulator final : public seat_dynamics {
 public:
  occupant_simulator(const occupant_model& model, linear::integrator method, common::time_ns step,
                     input_mode mode);

  // At rest relative to the floor at t = 0 (static equilibrium); returns the response there.
  body_response initial(const floor_motion& floor) override;
  // Integrates [t_k, t_k + h] with the floor signals of the mode held first-order between
  // `begin` and `end`; returns the response at the end of the interval.
  body_response advance(const floor_motion& begin, const floor_motion& end) override;
  // The same into `out`, reusing its vector and this seat's own vectors (no allocation).
  void advance_into(const floor_motion& begin, const floor_motion& end,
                    body_response& out) override;

  const std::vector<std::string>& point_names() const { return point_names_; }
  input_mode mode() const { return mode_; }
  common::time_ns step() const { return stepper_->step(); }
  // Relative state [q_r; q̇_r] (q − z_floor·1) whichever the mode.
  Eigen::VectorXd relative_state() const;

 private:
  void input_of(const floor_motion& floor, Eigen::VectorXd& u) const;
  void respond(const Eigen::VectorXd& u, body_response& r);

  input_mode mode_;
  std::vector<std::string> point_names_;
  linear::output_map outputs_;
  std::unique_ptr<linear::stepper> stepper_;
  std::optional<linear::end_stop> stop_;  // the seat's bump stop, where the model has one
  Eigen::VectorXd stop_gain_;
  floor_motion last_floor_{};
  Eigen::VectorXd u_begin_, u_end_, y_;  // a step's inputs and outputs, reused step after step
};

}  // namespace busride::occupant
