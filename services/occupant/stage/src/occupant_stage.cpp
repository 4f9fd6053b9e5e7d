#include "busride/occupant/occupant_stage.hpp"

#include <algorithm>

namespace busride::occupant {

occupant_stage::occupant_stage(const common::scenario& s, const occupant_model& model,
                               input_mode mode)
    : point_names_(model.point_names()) {
  for (std::size_t i = 0; i < s.seats.size(); ++i)
    seats_.push_back(model.make_seat(s.method, s.step_ns, mode));
  namespace st = ::busride::stage;
  // The whole floor (stage::floor_motion_signals): the seat models use z, vel_z and acc_z; the
  // horizontal axes travel on with the body responses to the floor rating (stage_host.cpp).
  inputs_.push_back({std::string(st::topic::floor_motion), true, s.seats,
                     st::floor_motion_signals(), st::hold::first_order});
  outputs_.push_back({std::string(st::topic::body_response), true, s.seats, point_names_});
  outputs_.push_back({std::string(st::topic::seat_force), true, s.seats, {"force_z"}});
  body_.assign(s.seats.size() * point_names_.size(), 0.0);
  force_.assign(s.seats.size(), 0.0);
  responses_.resize(s.seats.size());
}

namespace {

// z, vel_z, acc_z of a seat's floor_motion item (stage::floor_motion_signals: z, vel_z, acc_z,
// acc_x, acc_y).
floor_motion floor_item(std::span<const double> values, std::size_t seat) {
  const auto at = seat * ::busride::stage::floor_motion_signals().size();
  return {values[at], values[at + 1], values[at + 2]};
}

}  // namespace

void occupant_stage::publish(std::size_t seat, const body_response& r) {
  std::copy(r.acc_mps2.begin(), r.acc_mps2.end(),
            body_.begin() + static_cast<std::ptrdiff_t>(seat * point_names_.size()));
  force_[seat] = r.seat_force_n;
}

void occupant_stage::initialize(common::time_ns,
                                std::span<const ::busride::stage::input_values> in) {
  for (std::size_t i = 0; i < seats_.size(); ++i)
    publish(i, seats_[i]->initial(floor_item(in[0].begin, i)));
}

void occupant_stage::do_step(common::time_ns, common::time_ns,
                             std::span<const ::busride::stage::input_values> in) {
  for (std::size_t i = 0; i < seats_.size(); ++i) {
    seats_[i]->advance_into(floor_item(in[0].begin, i), floor_item(in[0].end, i), responses_[i]);
    publish(i, responses_[i]);
  }
}

body_response occupant_stage::initial(int seat, const floor_motion& floor) {
  return seats_.at(static_cast<std::size_t>(seat))->initial(floor);
}

body_response occupant_stage::advance(int seat, const floor_motion& begin,
                                      const floor_motion& end) {
  return seats_.at(static_cast<std::size_t>(seat))->advance(begin, end);
}

const std::vector<std::string>& occupant_stage::point_names() const {
  return point_names_;
}

}  // namespace busride::occupant
