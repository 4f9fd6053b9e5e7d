#pragma once
// A coach as data: rigid bodies (heave/pitch/roll) joined by springs, dampers and anti-roll bars,
// assembled into M q̈ + C q̇ + K q = G u with u = [z_road per contact..., ż_road per contact...].
// Coordinates are deviations from static equilibrium, so gravity enters only the static solution.
#include <Eigen/Dense>

#include <map>
#include <string>
#include <vector>

#include "busride/linear/linear_system.hpp"
#include "vehicle.pb.h"

namespace busride::vehicle {

// Seat mount on the floor body, relative to the body CG (vehicle frame origin).
struct seat_mount {
  std::string id;
  double x_m = 0.0;
  double y_m = 0.0;
  std::string where;  // file:line it came from, for error messages (may be empty)
};

// Road contact of a tyre, relative to the body CG.
struct tyre_contact {
  std::string name;
  double x_m = 0.0;
  double y_m = 0.0;
};

struct floor_outline {
  double x_min_m = 0.0, x_max_m = 0.0, y_min_m = 0.0, y_max_m = 0.0;
  bool defined() const { return x_max_m > x_min_m && y_max_m > y_min_m; }
  bool contains(double x, double y) const {
    return x >= x_min_m && x <= x_max_m && y >= y_min_m && y <= y_max_m;
  }
};

struct axle_load {
  std::string name;
  double computed_kg = 0.0;  // from the static solution (sum of tyre forces / g)
  double declared_kg = 0.0;  // from the configuration (0 if none declared)
};

// A mode with the names of the DOFs its shape refers to.
struct named_mode {
  linear::mode mode;
  std::string dominant_dof;  // DOF with the largest share of kinetic energy (M_ii·|shape_i|²)
};

// QCVN 09:2015/BGTVT (Vietnam's technical regulation for cars, as the source study applies it):
// the natural frequency of the sprung mass at full load must not exceed 2.5 Hz. Checked on the
// undamped frequency of every mode whose dominant DOF belongs to the floor body (its heave,
// pitch and roll); the preset's masses are taken as the loaded vehicle.
inline constexpr double qcvn_09_sprung_limit_hz = 2.5;
struct sprung_frequency_check {
  std::string dof;  // "body.heave", ...
  double frequency_hz = 0;
  bool pass = false;
};

class vehicle_model {
 public:
  // Validates and assembles; `where` names the source (file) in error messages.
  static vehicle_model from_config(const config::Vehicle& cfg, const std::string& where);
  // Same, with the file text so that errors can name the line of the offending field.
  static vehicle_model from_config(const config::Vehicle& cfg, const std::string& where,
                                   const std::string& text);
  // A preset name (configs/vehicles/<name>.textproto) or a path to a .textproto/.json file.
  static vehicle_model load(const std::string& preset_name_or_path);

  const std::string& name() const { return name_; }
  const linear::second_order_system& system() const { return system_; }
  const std::vector<tyre_contact>& contacts() const { return contacts_; }
  const floor_outline& floor() const { return floor_; }
  const std::string& floor_body() const { return floor_body_; }

  // Throws input_error naming the mount (and its file:line) if it is off the floor outline.
  void check_mounts(const std::vector<seat_mount>& mounts) const;

  // The system with one extra input column per mount: a vertical force (N, positive upward on
  // the floor body) at the mount. Column order: road inputs, then one per mount.
  // `coupled_mass_kg` (empty, or one per mount): the mass of the occupant model coupled there.
  // When the body includes occupant mass (included_occupant_mass_kg), each is removed from the
  // floor body as a point mass at its mount (M −= m·g·gᵀ, g = ∂w/∂q), because the coupled model
  // now carries it; throws common::input_error when they add up to more than the body includes.
  linear::second_order_system with_seat_forces(
      const std::vector<seat_mount>& mounts, const std::vector<double>& coupled_mass_kg = {}) const;
  double included_occupant_mass_kg() const { return included_occupant_mass_kg_; }
  double floor_height_m() const { return floor_height_m_; }

  // Rows z, ż, z̈ (m, m/s, m/s²) of the floor at each mount, in that order per mount, then for
  // each mount the fore-aft and lateral acceleration an accelerometer fixed to the floor senses
  // (m/s²): ẍ = h·θ̈ − g·θ and ÿ = −h·φ̈ + g·φ, h = floor_height_m, θ pitch and φ roll of the
  // floor body (the g terms: gravity seen along the tilted axes), for `sys` (system() or
  // with_seat_forces(); the D part covers all inputs of `sys`). 5 rows per mount in all.
  linear::output_map floor_motion_outputs(const std::vector<seat_mount>& mounts,
                                          const linear::second_order_system& sys) const;

  // ∂w/∂q of the vertical displacement w of a floor-body point (x, y) in the vehicle frame:
  // its rigid motion only (a flexible body's modal motion is known at its mount nodes only).
  Eigen::VectorXd floor_point_gradient(double x_m, double y_m) const;
  // ∂w/∂q at a seat mount: the rigid part, plus on a flexible body the modal part at the FE
  // mount node named as the seat (throws input_error, naming the seat, when there is none or it
  // lies more than 5 cm from the seat).
  Eigen::VectorXd mount_gradient(const seat_mount& mount) const;

  // Flexible floor body (config flexible_body): its elastic modes, in DOF order after the
  // rigid DOFs (DOF names "<floor body>.elastic1", ...). Empty when the body is rigid.
  struct elastic_mode {
    int number = 0;            // mode number in the FE analysis
    double frequency_hz = 0;   // free-body natural frequency
    double modal_mass_kg = 0;  // of the shape scaled to a largest mount displacement of 1
    double damping_ratio = 0;  // modal damping
    double omega_rad_s = 0;
    bool static_correction = false;  // a residual-flexibility pseudo-mode (DOF "…static1", …)
  };
  bool flexible() const { return !elastic_modes_.empty(); }
  const std::vector<elastic_mode>& elastic_modes() const { return elastic_modes_; }
  const std::string& modes_file() const { return modes_file_; }
  int rigid_dofs() const { return rigid_dofs_; }

  std::vector<named_mode> modes() const;
  // The QCVN 09:2015/BGTVT check of the floor body's modes, in mode order.
  std::vector<sprung_frequency_check> sprung_frequency_checks() const;
  // Receptance (K − ω²M + jωC)⁻¹G of system().
  Eigen::MatrixXcd frequency_response(double omega_rad_s) const;

  double total_mass_kg() const { return total_mass_kg_; }
  double gravity_m_s2() const { return gravity_; }
  // Static deflection under gravity with the road fixed at zero: K q = f_gravity.
  const Eigen::VectorXd& static_deflection() const { return static_q_; }
  // Compressive static load (N) carried by each road contact, in contacts() order.
  const Eigen::VectorXd& static_contact_loads_n() const { return static_contact_n_; }
  // One entry per declared axle (config axle_loads); computed from the static solution.
  const std::vector<axle_load>& static_axle_loads() const { return axle_loads_; }

  // Implausible values found while loading (e.g. a mode under 0.2 Hz, a tyre far softer than
  // a real one, axle loads the CG cannot reproduce). Loading still succeeds.
  std::vector<std::string> warnings() const { return warnings_; }

 private:
  std::string name_;
  std::string floor_body_;
  int floor_body_index_ = 0;
  linear::second_order_system system_;
  std::vector<tyre_contact> contacts_;
  floor_outline floor_;
  // DOF indices of the floor body (−1 when the body lacks that DOF) and its reference position.
  int floor_heave_ = -1, floor_pitch_ = -1, floor_roll_ = -1;
  double floor_ref_x_ = 0.0, floor_ref_y_ = 0.0;
  double total_mass_kg_ = 0.0;
  double included_occupant_mass_kg_ = 0.0;
  double floor_height_m_ = 0.0;
  double gravity_ = 9.81;
  Eigen::VectorXd static_q_;
  Eigen::VectorXd static_contact_n_;
  std::vector<axle_load> axle_loads_;
  std::vector<std::string> warnings_;
  struct mount_node {
    double x_m = 0, y_m = 0;
    Eigen::VectorXd phi_z;  // vertical displacement per unit modal coordinate (mass-normalised)
  };
  int rigid_dofs_ = 0;
  std::vector<elastic_mode> elastic_modes_;
  std::map<std::string, mount_node> mount_nodes_;
  std::string modes_file_;
};

// Directory of the shipped presets: common::config_dir() (env BUSRIDE_CONFIG_DIR first).
std::string config_dir();

// Seat layout: a preset name (configs/seats/<name>.textproto) or a path. Ids unique, values finite.
std::vector<seat_mount> load_seat_layout(const std::string& name_or_path);
// Same, and each seat checked against the floor outline of `model`.
std::vector<seat_mount> load_seat_layout(const std::string& name_or_path,
                                         const vehicle_model& model);

}  // namespace busride::vehicle
