#pragma once
// The seats of the batched topics. FloorMotion, SeatForce and BodyResponse carry every seat their
// publisher serves in one sample per step, so a step costs the same number of messages for one
// seat or 29. Writers fill a sample made for their seats; readers file it seat by seat into a
// step_inbox keyed (seat, k). Body points are named by their publisher (the occupant model's own
// names); a reader asks for the points it needs by name.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "busride/common/time.hpp"
#include "busride/dds/topics.hpp"
#include "busride/runtime/step_inbox.hpp"

namespace busride::component {

// The most steps one sample of a batched topic may hold: bounds a sample's size (29 seats'
// body responses of 32 steps are 60 kB) and a reader's work on one sample.
inline constexpr std::int64_t max_steps_per_sample = 32;

// One seat's floor motion as a reader keeps it.
struct seat_floor {
  double z_m = 0.0;
  double z_dot_mps = 0.0;
  double z_ddot_mps2 = 0.0;
  bool displacement_valid = true;
  double x_ddot_mps2 = 0.0;
  double y_ddot_mps2 = 0.0;
  bool operator==(const seat_floor&) const = default;
};

// One seat's body response, in the point order the reader asked for.
struct seat_body {
  std::vector<double> acc_mps2;
  double seat_force_n = 0.0;
  bool has_floor = false;                  // the publisher sent the floor it was driven by ...
  std::array<double, 3> floor_acc_mps2{};  // ... x, y, z
  bool operator==(const seat_body&) const = default;
};

// Files every seat of every step of a sample by (seat, k). A sample whose per-seat fields do not
// hold `steps` × seats values, or whose `steps` is below 1, throws std::runtime_error naming the
// topic, the step and the source.
void file_seats(dds::floor_motion& s, runtime::step_inbox<seat_floor>& in);
void file_seats(dds::seat_force& s, runtime::step_inbox<double>& in);
// Files each step of a wheel-input sample as a one-step sample under key "". `one`: where each
// step is put together (kept by the caller, so its vectors are reused sample after sample).
void file_steps(dds::wheel_input& s, runtime::step_inbox<dds::wheel_input>& in,
                common::time_ns step_ns, dds::wheel_input& one);
inline void file_steps(dds::wheel_input& s, runtime::step_inbox<dds::wheel_input>& in,
                       common::time_ns step_ns) {
  dds::wheel_input one;
  file_steps(s, in, step_ns, one);
}
// file_steps for a subscription's filer, at the run's step.
inline auto wheel_steps_filer(common::time_ns step_ns) {
  return [step_ns, one = dds::wheel_input{}](dds::wheel_input& s,
                                             runtime::step_inbox<dds::wheel_input>& in) mutable {
    file_steps(s, in, step_ns, one);
  };
}

// Files body responses with their accelerations in the order of `points`. A sample that lacks
// one of them throws common::input_error naming the point, the source and the points it has.
class body_filer {
 public:
  explicit body_filer(std::vector<std::string> points);
  void operator()(dds::body_response& s, runtime::step_inbox<seat_body>& in);

 private:
  std::vector<std::string> points_;
  // Per list of point names a publisher sent (one per occupant model), where each of points_
  // sits in it: mapped once per list, not per sample.
  std::vector<std::pair<std::vector<std::string>, std::vector<std::size_t>>> maps_;
  std::size_t last_ = 0;  // the map used last
  seat_body one_;         // each seat's value is put together here, its vector reused
};

// Samples of one step sized for `seats` (values zero), for a writer to fill and reuse step after
// step; with_floor: a body sample that also carries the floor x, y, z at each seat.
dds::floor_motion floor_sample(const std::string& run, const std::string& source,
                               const std::vector<std::string>& seats, bool displacement_valid);
dds::seat_force force_sample(const std::string& run, const std::vector<std::string>& seats);
dds::body_response body_sample(const std::string& run, const std::string& source,
                               const std::vector<std::string>& points,
                               const std::vector<std::string>& seats, bool with_floor = false);

// A writer that sends several steps per sample: clear_steps empties the sample (steps = 0, the
// per-step fields empty, their capacity kept); add_step appends step k (the first of the sample,
// or the one after its last), values zero, and returns its slot s: its seat i sits at
// s · seats + i of the per-seat fields (body: acc_mps2 at (s · seats + i) · points + j).
void clear_steps(dds::floor_motion& s);
void clear_steps(dds::body_response& s);
void clear_steps(dds::wheel_input& s);
std::size_t add_step(dds::floor_motion& s, common::step_index k, common::time_ns step_ns);
std::size_t add_step(dds::body_response& s, common::step_index k, common::time_ns step_ns,
                     bool with_floor);
std::size_t add_step(dds::wheel_input& s, common::step_index k, common::time_ns step_ns,
                     std::size_t contacts);
// Writes the steps the sample holds, if any, on `out` (a dds::writer of it) and empties it.
template <class writer, class sample>
void write_steps(writer& out, sample& s) {
  if (s.steps == 0) return;
  out.write(s);
  clear_steps(s);
}

}  // namespace busride::component
