#pragma once
// Linear second-order models  M q̈ + C q̇ + K q = G u  and their integration between
// communication points. Maths only: no physics, no DDS. Used by vehicle and occupant.
#include <Eigen/Dense>

#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "busride/common/time.hpp"

namespace busride::linear {

struct second_order_system {
  Eigen::MatrixXd mass;                  // M (n×n), symmetric positive definite
  Eigen::MatrixXd damping;               // C (n×n)
  Eigen::MatrixXd stiffness;             // K (n×n)
  Eigen::MatrixXd input;                 // G (n×m): generalized force per unit input
  std::vector<std::string> dof_names;    // n names
  std::vector<std::string> input_names;  // m names

  int dofs() const { return static_cast<int>(mass.rows()); }
  int inputs() const { return static_cast<int>(input.cols()); }
};

// First-order form with state x = [q; q̇]:  ẋ = A x + B u.
struct state_space {
  Eigen::MatrixXd a;  // 2n×2n
  Eigen::MatrixXd b;  // 2n×m
};
state_space to_state_space(const second_order_system& sys);

// A linear read-out y = C x + D u of the state and the inputs (e.g. accelerations, forces).
struct output_map {
  Eigen::MatrixXd c;
  Eigen::MatrixXd d;
  std::vector<std::string> names;
};
// Rows that read q̈ = M⁻¹(G u − C q̇ − K q) for every DOF.
output_map acceleration_outputs(const second_order_system& sys);

// Complex receptance H(jω) = (K − ω² M + jω C)⁻¹ G, displacement per unit input (n×m).
Eigen::MatrixXcd frequency_response(const second_order_system& sys, double omega_rad_s);

struct mode {
  double frequency_hz;           // damped natural frequency |Im λ| / 2π
  double undamped_frequency_hz;  // |λ| / 2π
  double damping_ratio;          // −Re λ / |λ|
  Eigen::VectorXcd shape;        // displacement part of the eigenvector, max |entry| = 1
};
// Modes from the eigenvalues of A (one per conjugate pair, ascending by undamped frequency).
// Overdamped (real) eigenvalue pairs are reported with frequency_hz = 0 and ζ ≥ 1.
std::vector<mode> modal_analysis(const second_order_system& sys);

enum class integrator { cvode, exact };
integrator parse_integrator(const std::string& name);  // "cvode" | "exact"
std::string to_string(integrator method);

struct cvode_options {
  double relative_tolerance = 1e-10;
  double absolute_tolerance = 1e-13;
  int max_steps = 100000;
};

// Advances the state over one communication interval [t_k, t_k + h] with the input held as a
// first-order hold between u_begin = u(t_k) and u_end = u(t_k + h).
class stepper {
 public:
  virtual ~stepper() = default;
  virtual void reset(const Eigen::VectorXd& x0) = 0;
  virtual void advance(const Eigen::VectorXd& u_begin, const Eigen::VectorXd& u_end) = 0;
  virtual const Eigen::VectorXd& state() const = 0;
  virtual common::time_ns step() const = 0;
};

// Exact discretisation (matrix exponential of an augmented matrix), first-order hold.
std::unique_ptr<stepper> make_exact_stepper(const state_space& ss, common::time_ns step);
// SUNDIALS CVODE (BDF, dense linear solver) integrating ẋ = A x + B u(t) with u(t) the FOH.
std::unique_ptr<stepper> make_cvode_stepper(const state_space& ss, common::time_ns step,
                                            const cvode_options& options = {});
std::unique_ptr<stepper> make_stepper(integrator method, const state_space& ss,
                                      common::time_ns step);

// A bump stop: a spring that engages beyond a limit of one linear read-out r = c·x + d·u of the
// state and the inputs (e.g. a seat's travel relative to the floor). Beyond |r| > limit it adds
// f = −stiffness·(|r| − limit)·sign(r) along b:  ẋ = A x + B u + b·f.  Piecewise linear, so the
// system is linear in each of the three regimes (below −limit, between, above).
struct end_stop {
  Eigen::RowVectorXd c;  // 1×2n
  Eigen::RowVectorXd d;  // 1×m
  Eigen::VectorXd b;     // 2n: [0; M⁻¹ g] for a generalized force direction g
  double limit = 0;      // > 0
  double stiffness = 0;  // >= 0
  // f at r (0 inside the limits).
  double force(double r) const;
};

// Steppers of ẋ = A x + B u + b·f(c·x + d·u):
//  - exact: each regime integrated exactly (first-order hold, as make_exact_stepper); a step that
//    ends in another regime is split where r crosses the limit (regula falsi on the exact
//    solution to 1e-13 of the step) and continued in the next regime from there. A crossing and
//    its return inside one step go unseen: keep the step well under the stop's contact time.
//  - cvode: the nonlinear right-hand side and its regime's Jacobian; CVODE's root finding stops
//    the integration at each crossing and restarts it there, so no step straddles the kink.
// Throws std::invalid_argument for sizes that do not fit ss, a limit <= 0 or a negative
// stiffness.
std::unique_ptr<stepper> make_stepper(integrator method, const state_space& ss,
                                      common::time_ns step, const end_stop& stop);

}  // namespace busride::linear
