#pragma once
// One seat's occupant between communication points, whatever the model behind it: a lumped
// linear model (occupant_simulator) or an FMI 2.0 co-simulation FMU (fmu_model). The floor
// motion of each interval [t_k, t_k+1] is given at both ends (first-order hold).
#include <memory>
#include <string>
#include <vector>

namespace busride::occupant {

// Vertical floor motion at the seat mount at one communication point (positive up).
struct floor_motion {
  double z_m = 0.0;
  double z_dot_mps = 0.0;
  double z_ddot_mps2 = 0.0;
};

// Response at one communication point.
struct body_response {
  std::vector<double> acc_mps2;  // absolute vertical acceleration per point, model order
  double seat_force_n = 0.0;     // force of the seat suspension on the floor, positive up
};

// Which floor signals drive the model.
enum class input_mode {
  floor_acceleration,  // z̈ only, relative coordinates (sensor input; no drift)
  floor_displacement,  // z and ż, absolute coordinates
};
input_mode parse_input_mode(const std::string& name);  // "acceleration" | "displacement"
std::string to_string(input_mode mode);

class seat_dynamics {
 public:
  virtual ~seat_dynamics() = default;
  // At rest relative to the floor at t = 0 (static equilibrium); returns the response there.
  virtual body_response initial(const floor_motion& floor) = 0;
  // Integrates [t_k, t_k + h] with the floor held first-order between `begin` and `end`;
  // returns the response at the end of the interval.
  virtual body_response advance(const floor_motion& begin, const floor_motion& end) = 0;
  // advance() into `out`, whose vector a model may reuse step after step (issue 25: no heap
  // allocation on a step); by default it is assigned what advance() returns.
  virtual void advance_into(const floor_motion& begin, const floor_motion& end,
                            body_response& out) {
    out = advance(begin, end);
  }
};

}  // namespace busride::occupant
