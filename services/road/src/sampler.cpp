#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "busride/common/error.hpp"
#include "busride/road/road.hpp"

namespace busride::road {

wheel_input_sampler::wheel_input_sampler(const road_model& road, std::vector<contact> contacts,
                                         double speed_mps, double start_s_m)
    : road_(road), contacts_(std::move(contacts)), speed_mps_(speed_mps), start_s_m_(start_s_m) {
  if (!std::isfinite(speed_mps) || speed_mps < 0.0)
    throw common::input_error("speed",
                              "must be finite and >= 0 m/s, got " + std::to_string(speed_mps));
  if (!std::isfinite(start_s_m))
    throw common::input_error("start_s", "must be finite, got " + std::to_string(start_s_m));
  if (contacts_.empty()) throw common::input_error("contacts", "no tyre contact given");
  double front_x = -HUGE_VAL;
  for (const auto& c : contacts_) {
    const std::string where = "contact '" + c.name + "'";
    if (!std::isfinite(c.x_m) || !std::isfinite(c.y_m))
      throw common::input_error(where, "position must be finite");
    // The track is chosen by the side of the vehicle; a centre-line contact has none.
    if (c.y_m == 0.0)
      throw common::input_error(where, "y = 0 m: a contact must be left (y > 0) or right (y < 0)");
    tracks_.push_back(c.y_m > 0.0 ? left_track : right_track);
    front_x = std::max(front_x, c.x_m);
  }
  if (road_.has_lead_in()) road_ = road_.anchored(start_s_m_ + front_x);
}

double wheel_input_sampler::contact_s(std::size_t index, common::time_ns t) const {
  return start_s_m_ + speed_mps_ * common::to_seconds(t) + contacts_.at(index).x_m;
}

void wheel_input_sampler::sample(common::time_ns t, Eigen::Ref<Eigen::VectorXd> elevation_m,
                                 Eigen::Ref<Eigen::VectorXd> rate_mps) const {
  const auto n = static_cast<Eigen::Index>(contacts_.size());
  if (elevation_m.size() != n || rate_mps.size() != n)
    throw std::invalid_argument(
        "wheel_input_sampler::sample: output size " + std::to_string(elevation_m.size()) + "/" +
        std::to_string(rate_mps.size()) + " != " + std::to_string(n) + " contacts");
  const double travelled = start_s_m_ + speed_mps_ * common::to_seconds(t);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    double z = 0.0, dz = 0.0;
    road_.evaluate(tracks_[k], travelled + contacts_[k].x_m, z, dz);
    elevation_m(i) = z;
    rate_mps(i) = dz * speed_mps_;
  }
}

}  // namespace busride::road
