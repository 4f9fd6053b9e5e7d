#include "busride/road/road_stage.hpp"

#include <algorithm>

namespace busride::road {

road_stage::road_stage(const common::scenario& s, std::vector<contact> contacts)
    : contacts_(contacts.size()), step_ns_(s.step_ns) {
  std::vector<std::string> names;
  for (const auto& c : contacts) names.push_back(c.name);
  outputs_.push_back({std::string(::busride::stage::topic::wheel_input),
                      false,
                      {},
                      ::busride::stage::wheel_input_signals(names)});
  wheel_input_ = Eigen::VectorXd::Zero(2 * static_cast<Eigen::Index>(contacts_));
  double front_x = -1e300;
  for (const auto& c : contacts) front_x = std::max(front_x, c.x_m);
  auto model = road_model::from_config(s.road, "scenario '" + s.id + "' road");
  // A bump given by lead-in is met by the front wheels after that distance (contact at s = x_c).
  if (model.has_lead_in()) model = model.anchored(front_x);
  sampler_ = std::make_unique<wheel_input_sampler>(model, std::move(contacts), s.speed_mps());
}

void road_stage::sample(common::step_index k, Eigen::VectorXd& wheel_input) const {
  const auto n = static_cast<Eigen::Index>(contacts_);
  wheel_input.resize(2 * n);
  sampler_->sample(common::step_time(k, step_ns_), wheel_input.head(n), wheel_input.tail(n));
}

void road_stage::sample_at(common::time_ns t) {
  const auto n = static_cast<Eigen::Index>(contacts_);
  sampler_->sample(t, wheel_input_.head(n), wheel_input_.tail(n));
}

void road_stage::initialize(common::time_ns t0, std::span<const ::busride::stage::input_values>) {
  sample_at(t0);
}

// A source without feedthrough: the value at t + h is known before anyone integrates the step.
void road_stage::do_step(common::time_ns t, common::time_ns h,
                         std::span<const ::busride::stage::input_values>) {
  sample_at(t + h);
}

}  // namespace busride::road
