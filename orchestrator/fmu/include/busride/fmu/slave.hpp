#pragma once
// One exported FMU's model behind the FMI calls (fmi2_runtime.cpp): its variables, as the
// exporter writes them into modelDescription.xml, and its stages stepped over int64-ns time.
//   road:     the road table; outputs <contact>.z, <contact>.vel_z.
//   vehicle:  inputs <contact>.z, <contact>.vel_z (and, two-way, <seat>.seat.force_z); outputs
//             <seat>.floor.{z,vel_z,acc_z,acc_x,acc_y}.
//   occupant: one seat; inputs floor.acc_z, floor.vel_z, floor.z; outputs <point>.acc_z and
//             seat.force_z; the constant total_mass_kg (the variables busride's importer reads).
//   chain:    road → vehicle → occupants → rating as a stage_chain; outputs the columns of
//             `busride simulate`, then <seat>.<point>.a_w and .vdv so far.
// A state is the time, the inputs and every stage's state (linear systems' x, the rating's sums,
// filter memory and window, the outputs): its size does not grow with the steps taken.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "busride/fmu/model_data.hpp"
#include "busride/stage/stage_chain.hpp"

namespace busride::fmu {

class fmu_stage;

enum class causality { input, output, local };

struct variable {
  std::string name;
  causality kind = causality::output;
  std::string unit;  // "m", "m/s", "m/s2", "N", "kg", "m/s1.75"
  std::string description;
  double start = 0;                     // inputs and the constant
  std::vector<std::size_t> depends_on;  // outputs: the inputs (variable indices) fed through
  // Where the value lives: an output's stage (in the chain; 0 otherwise), port and index in it;
  // an input's index among the inputs.
  std::size_t stage = 0, port = 0, index = 0;
};

// The variables of an FMU of model `d`, in value-reference order (value reference = index).
std::vector<variable> variables_of(const model_data& d);

class slave {
 public:
  // Throws std::runtime_error when the model data is incomplete.
  explicit slave(model_data d);
  ~slave();
  const std::vector<variable>& variables() const { return variables_; }
  const std::string& kind() const { return kind_; }
  common::time_ns step() const { return step_; }
  common::time_ns time() const { return t_; }
  bool initialized() const { return initialized_; }

  // Back to the state after instantiation: inputs at their start values, no derivatives.
  void reset();
  // Throw std::invalid_argument naming the variable for a bad reference, a variable that is not
  // an input, or a non-finite value.
  void set(std::size_t vr, double value);
  void set_derivative(std::size_t vr, double value);  // first derivative of an input, per s
  double get(std::size_t vr);
  // The outputs at t0 from the inputs set so far (again after any change of the inputs).
  void initialize(common::time_ns t0);
  // [t, t + h] with each input ramping from its value at t with its derivative. Throws
  // std::invalid_argument when t is not the FMU's time or h is not a step it can take.
  void do_step(common::time_ns t, common::time_ns h);

  // The state as bytes, and back (throws std::invalid_argument for bytes of another model).
  std::string save() const;
  void restore(const std::string& bytes);

 private:
  void build();
  void apply(const std::string& bytes);
  void step_stages(common::time_ns h);
  void refresh();
  std::string kind_;
  model_data data_;
  std::vector<variable> variables_;
  common::time_ns step_;
  std::uint64_t data_hash_;  // a state names the model it belongs to
  std::size_t inputs_ = 0;
  std::unique_ptr<stage::stage> single_;          // road, vehicle, occupant
  std::unique_ptr<stage::stage_chain> chain_;     // chain
  std::vector<fmu_stage*> stages_;                // single_ or the chain's, in step order
  std::vector<std::vector<double>> begin_, end_;  // per input port of single_
  std::vector<double> u_, du_;                    // per input
  bool initialized_ = false, stale_ = false, stepped_ = false;
  common::time_ns t0_ = 0, t_ = 0;
};

}  // namespace busride::fmu
