#pragma once
// Helpers the FE sources share: numbers as ccx reads them, and node positions.
#include <Eigen/Dense>

#include <sstream>
#include <string>

#include "fe_body.pb.h"

namespace busride::vehicle::fem::detail {

inline std::string num(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  std::string t = s.str();
  // ccx reads an entry without a decimal point as an integer (a DOF number in *SPRING).
  if (t.find_first_of(".eE") == std::string::npos) t += ".";
  return t;
}

inline Eigen::Vector3d position(const config::FeNode& n) {
  return {n.x_m(), n.y_m(), n.z_m()};
}

}  // namespace busride::vehicle::fem::detail
