#pragma once
// Shared helpers of the vehicle tests: a small hand-checkable 7-DOF vehicle as text.
#include <filesystem>
#include <fstream>
#include <string>

#include "busride/common/text_config.hpp"
#include "busride/vehicle/vehicle_model.hpp"

namespace busride::vehicle::testing {

// Geometry and values of the small vehicle (distinct numbers so sign/index errors show).
struct small_vehicle {
  double m = 1000, iy = 2000, ix = 500;  // body
  double m1 = 80, i1 = 40, m2 = 120, i2 = 60;
  double a = 1.2, b = 1.8, s = 0.5, t = 0.8;  // CG-front, CG-rear, spring and tyre half-spacing
  double k1 = 20000, k2 = 21000, k3 = 30000, k4 = 32000;  // FL, FR, RL, RR springs
  double c1 = 1100, c2 = 1200, c3 = 1500, c4 = 1600;
  double kt1 = 200000, kt2 = 210000, kt3 = 300000, kt4 = 310000;
  double ct1 = 100, ct2 = 110, ct3 = 120, ct4 = 130;
  double kf = 5000, kr = 7000;  // anti-roll bars

  std::string text() const;
};

inline std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

inline std::string small_vehicle::text() const {
  auto body = [](const std::string& name, double mass, double iy_, double ix_,
                 const std::string& dofs, double x) {
    return "bodies { name: \"" + name + "\" mass_kg: " + num(mass) +
           " pitch_inertia_kg_m2: " + num(iy_) + " roll_inertia_kg_m2: " + num(ix_) + " " + dofs +
           " x_m: " + num(x) + " }\n";
  };
  auto spring = [](const std::string& name, double k, double c, double x, double y,
                   const std::string& lower) {
    return "elements { name: \"" + name + "\" stiffness_n_per_m: " + num(k) +
           " damping_n_s_per_m: " + num(c) + "\n  upper { body: \"body\" x_m: " + num(x) +
           " y_m: " + num(y) + " }\n  lower_point { body: \"" + lower + "\" x_m: " + num(x) +
           " y_m: " + num(y) + " }\n}\n";
  };
  auto tyre = [](const std::string& name, double k, double c, const std::string& axle, double x,
                 double y, const std::string& contact) {
    return "elements { name: \"" + name + "\" stiffness_n_per_m: " + num(k) +
           " damping_n_s_per_m: " + num(c) + "\n  upper { body: \"" + axle + "\" x_m: " + num(x) +
           " y_m: " + num(y) + " }\n  road_contact: \"" + contact + "\"\n}\n";
  };
  std::string out = "name: \"small\"\nfloor_body: \"body\"\n";
  out += "floor { x_min_m: -3 x_max_m: 3 y_min_m: -1 y_max_m: 1 }\n";
  out += body("body", m, iy, ix, "dofs: HEAVE dofs: PITCH dofs: ROLL", 0.0);
  out += body("front_axle", m1, 0, i1, "dofs: HEAVE dofs: ROLL", a);
  out += body("rear_axle", m2, 0, i2, "dofs: HEAVE dofs: ROLL", -b);
  out += "contacts { name: \"fl\" x_m: " + num(a) + " y_m: " + num(t) + " }\n";
  out += "contacts { name: \"fr\" x_m: " + num(a) + " y_m: " + num(-t) + " }\n";
  out += "contacts { name: \"rl\" x_m: " + num(-b) + " y_m: " + num(t) + " }\n";
  out += "contacts { name: \"rr\" x_m: " + num(-b) + " y_m: " + num(-t) + " }\n";
  out += spring("susp_fl", k1, c1, a, s, "front_axle");
  out += spring("susp_fr", k2, c2, a, -s, "front_axle");
  out += spring("susp_rl", k3, c3, -b, s, "rear_axle");
  out += spring("susp_rr", k4, c4, -b, -s, "rear_axle");
  out += tyre("tyre_fl", kt1, ct1, "front_axle", a, t, "fl");
  out += tyre("tyre_fr", kt2, ct2, "front_axle", a, -t, "fr");
  out += tyre("tyre_rl", kt3, ct3, "rear_axle", -b, t, "rl");
  out += tyre("tyre_rr", kt4, ct4, "rear_axle", -b, -t, "rr");
  out +=
      "torsion_springs { name: \"arb_f\" body_a: \"body\" body_b: \"front_axle\" "
      "stiffness_n_m_per_rad: " +
      num(kf) + " }\n";
  out +=
      "torsion_springs { name: \"arb_r\" body_a: \"body\" body_b: \"rear_axle\" "
      "stiffness_n_m_per_rad: " +
      num(kr) + " }\n";
  return out;
}

inline vehicle_model model_from_text(const std::string& text, const std::string& name = "test") {
  config::Vehicle cfg;
  common::parse_text_config(text, name, cfg);
  return vehicle_model::from_config(cfg, name, text);
}

// Writes `text` to a fresh file under the test binary dir and returns its path.
inline std::string write_temp(const std::string& file_name, const std::string& text) {
  const auto dir = std::filesystem::path(BUSRIDE_BINARY_DIR) / "test_vehicle_tmp";
  std::filesystem::create_directories(dir);
  const auto path = dir / file_name;
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace busride::vehicle::testing
