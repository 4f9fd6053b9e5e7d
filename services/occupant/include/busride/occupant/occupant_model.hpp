#pragma once
// A seat-occupant model seen from outside: named points and linear dynamics driven by the floor
// at the seat mount. Lumped mass-spring models are one implementation; any model that can give
// these linear systems (modal, FE-reduced, identified) fits the same interface.
//
// Conventions: vertical displacements about static equilibrium, positive up; the static weight
// is not part of any force. The seat-mount force is the force the seat suspension exerts ON THE
// FLOOR, positive upward: F = Σ_floor links k·(q_i − z_floor) + c·(q̇_i − ż_floor), minus
// m_r·z̈_floor for a mass m_r riding rigidly on a rigid seat. With the occupant moving as a whole
// this equals −Σ m_i·(absolute acceleration of mass i). On a rigid seat (a body without its
// seat, as the biodynamic literature measures it) the "floor" is the seat surface.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "busride/common/time.hpp"
#include "busride/linear/linear_system.hpp"
#include "busride/occupant/seat_dynamics.hpp"

namespace busride::occupant {

// The seat's travel limit and bump stop (configs/schema/occupant.proto, occupant_link): on the
// link of the seat DOF to the floor; r = q_seat − z_floor. Beyond |r| > limit_m a stop of
// stiffness_n_per_m (0: none, the limit is only reported) pushes the seat back with
// f = −k (|r| − limit) sign r.
struct seat_travel_stop {
  int dof = 0;
  double limit_m = 0;
  double stiffness_n_per_m = 0;
  // Per output row (the points, then the seat-mount force): what 1 N of stop force on the seat
  // adds to it (1/m_seat for the points on the seat mass, −1 for the force on the floor).
  Eigen::VectorXd output_gain;
};

class occupant_model {
 public:
  virtual ~occupant_model() = default;

  virtual const std::string& name() const = 0;
  // Output points in model order: the body points, and "seat" unless the body sits on a rigid
  // seat (whose motion is the floor's).
  virtual const std::vector<std::string>& point_names() const = 0;

  // Absolute coordinates q, inputs u = [z_floor, ż_floor]:  M q̈ + C q̇ + K q = G u.
  virtual const linear::second_order_system& absolute_system() const = 0;
  // Relative coordinates q_r = q − z_floor·1, input u = [a_floor]:
  // M q̈_r + C q̇_r + K q_r = −M·1·a_floor  (acceleration-only input, no integration drift).
  virtual const linear::second_order_system& relative_system() const = 0;

  // Read-outs y = C x + D u on the state x = [q; q̇] of each system: one row per point (its
  // absolute acceleration, m/s²) in point_names() order, then the seat-mount force (N).
  virtual const linear::output_map& absolute_outputs() const = 0;
  virtual const linear::output_map& relative_outputs() const = 0;

  // One seat of this model (for a linear model: an occupant_simulator of its systems).
  virtual std::unique_ptr<seat_dynamics> make_seat(linear::integrator method, common::time_ns step,
                                                   input_mode mode) const;
  // The mass that moves when the whole model translates with the floor (1ᵀ M 1 of the absolute
  // system; the sum of the masses of a lumped model): what the vehicle carries at the mount.
  virtual double translational_mass_kg() const;
  // False for a model that is not a set of matrices (an FMU): the *_system() and *_outputs()
  // calls then throw, and its frequency response is measured by simulating it.
  virtual bool has_linear_systems() const { return true; }
  // The seat's travel limit, where the model has one.
  virtual std::optional<seat_travel_stop> seat_travel() const { return std::nullopt; }
};

// Index of `point` in model.point_names(); throws std::out_of_range naming the model if absent.
int point_index(const occupant_model& model, const std::string& point);

// Loads configs/occupants/<name>.textproto (under common::config_dir(): BUSRIDE_CONFIG_DIR in the
// environment, the installed or the source tree's configs) when given a bare name, or the file at a
// path (.textproto or .json, or an FMI 2.0 co-simulation .fmu: fmu_model.hpp). Bad files throw
// common::input_error naming file, line and field.
std::unique_ptr<occupant_model> load_occupant_model(const std::string& name_or_path);

// Names of the models shipped in the configs directory (file stems), sorted.
std::vector<std::string> available_occupant_models();

}  // namespace busride::occupant
