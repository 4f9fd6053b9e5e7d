#include "busride/component/body_points.hpp"

#include "busride/common/error.hpp"

namespace busride::component {

double& body_point(dds::body_response& r, const std::string& point) {
  if (point == "seat") return r.seat_acc_mps2;
  if (point == "pelvis") return r.pelvis_acc_mps2;
  if (point == "chest") return r.chest_acc_mps2;
  if (point == "head") return r.head_acc_mps2;
  throw common::input_error("occupant model", "point '" + point +
                                                  "' has no field in BodyResponse (seat, "
                                                  "pelvis, chest, head)");
}

double body_point(const dds::body_response& r, const std::string& point) {
  return body_point(const_cast<dds::body_response&>(r), point);
}

void check_body_points(const std::vector<std::string>& points, const std::string& where) {
  dds::body_response probe;
  for (const auto& p : points) {
    try {
      body_point(probe, p);
    } catch (const common::input_error& e) {
      throw common::input_error(where, e.what());
    }
  }
}

}  // namespace busride::component
