#pragma once
// One interface for every component's step function, after libcosim's slave: a stage is set up
// from its part of the run (its constructor), then initialized at t0 and stepped over
// [t, t + h] in int64-ns time, and finished once at the end. It declares what it reads and
// writes as ports: a topic of the run, per seat or for the whole run, with the names of its
// values. The in-process chain (stage_chain) wires stages by those declarations; the same
// objects run inside the component processes. No DDS and no physics here.
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "busride/common/time.hpp"

namespace busride::stage {

// The topics stages exchange (the DDS topics of docs/time-and-lockstep.md carry the same).
namespace topic {
inline constexpr std::string_view wheel_input = "wheel_input";      // road → vehicle
inline constexpr std::string_view floor_motion = "floor_motion";    // vehicle → occupant, rating
inline constexpr std::string_view body_response = "body_response";  // occupant → rating
inline constexpr std::string_view seat_force = "seat_force";        // occupant → vehicle, two-way
inline constexpr std::string_view vehicle_state = "vehicle_state";  // vehicle's [q; q̇]
// A body sensor's measurement beside the occupant model (--side-by-side) → rating.
inline constexpr std::string_view measured_body = "measured_body";
}  // namespace topic

// The values of the topics whose layout every side shares: wheel_input's item is `<contact>.z` of
// every contact, then `<contact>.vel_z` of every contact; a seat's floor_motion item is
// z, vel_z, acc_z, acc_x, acc_y (the columns of `busride simulate`).
std::vector<std::string> wheel_input_signals(const std::vector<std::string>& contact_names);
const std::vector<std::string>& floor_motion_signals();

// Which values of an input a stage uses over a step [t, t + h]: the value at t + h only (a sink
// samples its input), the value at t held over the step (explicit coupling), or both ends
// (first-order hold).
enum class hold { sample, zero_order, first_order };

// What a port carries: one item of `signals` for the run, or one per seat of `seats` (seat-major:
// the value of seat i, signal j sits at i · signals.size() + j).
struct port {
  std::string topic;
  bool per_seat = false;
  std::vector<std::string> seats;       // per_seat only
  std::vector<std::string> signals;     // the values of one item
  hold input_hold = hold::first_order;  // inputs only
  std::size_t items() const { return per_seat ? seats.size() : 1; }
  std::size_t size() const { return items() * signals.size(); }
};

// An input port's values at both ends of a step, in the port's declared layout (at
// initialization both are the values at t0).
struct input_values {
  std::span<const double> begin;  // at t
  std::span<const double> end;    // at t + h (hold::zero_order: not given)
};

// One figure of a run's rating: a line of metrics.csv (seat,point,metric,value,unit).
struct metric_row {
  std::string seat;
  std::string point;
  std::string metric;
  double value = 0;
  std::string unit;
};

class stage {
 public:
  virtual ~stage() = default;
  // "road", "vehicle", "occupant", "evaluator", …
  virtual std::string_view kind() const = 0;
  const std::vector<port>& inputs() const { return inputs_; }
  const std::vector<port>& outputs() const { return outputs_; }
  // The outputs at t0 from the inputs at t0 (one value per input, in inputs() order).
  virtual void initialize(common::time_ns t0, std::span<const input_values> in) = 0;
  // Advances [t, t + h] and leaves the outputs at t + h.
  virtual void do_step(common::time_ns t, common::time_ns h, std::span<const input_values> in) = 0;
  // The latest values of output port i, in its declared layout.
  virtual std::span<const double> output(std::size_t port) const = 0;
  // After the last step: the stage's figures of the run (a rating stage's metrics; none else).
  virtual std::vector<metric_row> finish() { return {}; }

 protected:
  std::vector<port> inputs_;
  std::vector<port> outputs_;
};

// Index of the output port on `topic` of `s`; throws std::invalid_argument naming the stage.
std::size_t output_port(const stage& s, std::string_view topic);

}  // namespace busride::stage
