#pragma once
// The occupants' step function: one occupant simulator per seat of the scenario, each driven by
// its seat's floor motion over [t_k, t_k+1]. The same object runs inside `busride simulate`
// (orchestrator/chain) and the occupant process (occupant/component). No DDS.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "busride/occupant/occupant_model.hpp"
#include "busride/occupant/occupant_simulator.hpp"
#include "busride/scenario/scenario.hpp"
#include "busride/stage/stage.hpp"

namespace busride::occupant {

// As a stage: input floor_motion per seat (stage::floor_motion_signals; first-order hold); outputs
// body_response per seat (the acceleration of every body point, named as the model names them)
// and seat_force per seat ("force_z": the seat's force on the floor, positive up).
class occupant_stage final : public ::busride::stage::stage {
 public:
  // One simulator per seat of `s`, all of `model`.
  occupant_stage(const common::scenario& s, const occupant_model& model,
                 input_mode mode = input_mode::floor_acceleration);
  body_response initial(int seat, const floor_motion& floor);
  body_response advance(int seat, const floor_motion& begin, const floor_motion& end);
  const std::vector<std::string>& point_names() const;
  int seats() const { return static_cast<int>(seats_.size()); }

  std::string_view kind() const override { return "occupant"; }
  void initialize(common::time_ns t0, std::span<const ::busride::stage::input_values> in) override;
  void do_step(common::time_ns t, common::time_ns h,
               std::span<const ::busride::stage::input_values> in) override;
  std::span<const double> output(std::size_t port) const override {
    return port == 0 ? std::span<const double>(body_) : std::span<const double>(force_);
  }

 private:
  void publish(std::size_t seat, const body_response& r);
  std::vector<std::unique_ptr<seat_dynamics>> seats_;
  std::vector<std::string> point_names_;
  std::vector<double> body_, force_;      // the outputs, seat-major
  std::vector<body_response> responses_;  // each seat's last, reused step after step
};

}  // namespace busride::occupant
