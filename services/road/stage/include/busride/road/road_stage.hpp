#pragma once
// The road's step function: elevation and elevation rate at every tyre contact at t_k. The same
// object runs inside `busride simulate` (orchestrator/chain) and the road process
// (road/component), so both paths execute identical arithmetic. No DDS.
#include <Eigen/Dense>

#include <string_view>

#include <memory>
#include <vector>

#include "busride/scenario/scenario.hpp"
#include "busride/road/road.hpp"
#include "busride/stage/stage.hpp"

namespace busride::road {

// The road contacts of a vehicle's tyre contacts (anything with name, x_m and y_m), in their
// order: the one conversion the in-process chain and the road process share, without the road
// depending on the vehicle library.
template <class TyreContacts>
std::vector<contact> contacts_of(const TyreContacts& tyres) {
  std::vector<contact> contacts;
  for (const auto& t : tyres) contacts.push_back({t.name, t.x_m, t.y_m});
  return contacts;
}

// As a stage: no inputs; output wheel_input (one item: wheel_input_signals of its contacts).
class road_stage final : public ::busride::stage::stage {
 public:
  // `contacts`: the vehicle's tyre contacts relative to its CG, in the vehicle's contact order.
  // Throws common::input_error naming the scenario's road for a bad road configuration.
  road_stage(const common::scenario& s, std::vector<contact> contacts);
  // Fills [elevation per contact..., rate per contact...] at step k.
  void sample(common::step_index k, Eigen::VectorXd& wheel_input) const;
  int size() const { return 2 * static_cast<int>(contacts_); }

  std::string_view kind() const override { return "road"; }
  void initialize(common::time_ns t0, std::span<const ::busride::stage::input_values>) override;
  void do_step(common::time_ns t, common::time_ns h,
               std::span<const ::busride::stage::input_values>) override;
  std::span<const double> output(std::size_t) const override {
    return {wheel_input_.data(), static_cast<std::size_t>(wheel_input_.size())};
  }

 private:
  void sample_at(common::time_ns t);
  std::unique_ptr<wheel_input_sampler> sampler_;
  std::size_t contacts_ = 0;
  common::time_ns step_ns_;
  Eigen::VectorXd wheel_input_;  // the output at the last time stepped to
};

}  // namespace busride::road
