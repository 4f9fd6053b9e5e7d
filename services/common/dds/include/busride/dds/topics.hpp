#pragma once
// Vendor-neutral samples of every busride topic. Each struct mirrors one @final struct of
// idl/busride.idl field for field (same order, same types); the backends convert to and from the
// generated vendor types, so nothing above the transport ever includes vendor headers.
// Time is int64 nanoseconds (docs/time-and-lockstep.md#time); every data sample carries (run, k)
// and t_k = k·h.
#include <cstdint>
#include <string>
#include <vector>

namespace busride::dds {

// Road → vehicle: elevation and elevation rate at every tyre contact, in the vehicle's fixed
// contact order (front-left, front-right, rear-left, rear-right, ...).
struct wheel_input {
  std::string run;
  std::int64_t k = 0;
  std::int64_t time_ns = 0;
  std::vector<double> elevation_m;
  std::vector<double> elevation_rate_mps;
  // Steps k .. k + steps - 1; elevation_m and elevation_rate_mps are step-major (step s, contact
  // c at s · contacts + c).
  std::int64_t steps = 1;
  bool operator==(const wheel_input&) const = default;
};

// Vehicle (or a floor sensor) → occupant: the floor motion of every seat its publisher serves at
// steps k .. k + steps - 1, in one sample (unkeyed; readers file each seat by (seat, k), see
// component/seat_samples.hpp). seat, z_m, z_dot_mps and z_ddot_mps2 have one entry per seat and
// step.
struct floor_motion {
  std::string run;
  std::int64_t k = 0;
  std::int64_t time_ns = 0;
  std::string source;  // "vehicle" or "sensor:<file>"
  // false for acceleration-only sources (accelerometers): z_m and z_dot_mps are then meaningless.
  bool displacement_valid = true;
  std::vector<std::string> seat;
  std::vector<double> z_m;
  std::vector<double> z_dot_mps;
  std::vector<double> z_ddot_mps2;
  // Fore-aft and lateral, as a floor-fixed accelerometer senses them (0 from a z-only sensor).
  std::vector<double> x_ddot_mps2;
  std::vector<double> y_ddot_mps2;
  // Steps k .. k + steps - 1; the per-seat fields are step-major (step s, seat i at
  // s · seat.size() + i).
  std::int64_t steps = 1;
  bool operator==(const floor_motion&) const = default;
};

// Occupant → vehicle in two-way coupling: one force per seat. Positive pushes the floor down.
struct seat_force {
  std::string run;
  std::int64_t k = 0;
  std::int64_t time_ns = 0;
  std::vector<std::string> seat;
  std::vector<double> force_n;
  bool operator==(const seat_force&) const = default;
};

// Occupant (or body-worn sensors) → evaluator: vertical accelerations (m/s²) at the publisher's
// named points of every seat it serves; acc_mps2 is seat-major (seat i, point j at
// i · point.size() + j, then the next step's seats), seat_force_n has one entry per seat and step.
struct body_response {
  std::string run;
  std::int64_t k = 0;
  std::int64_t time_ns = 0;
  std::string source;  // "occupant:<model>" or "sensor:<source>"
  std::vector<std::string> point;
  std::vector<std::string> seat;
  std::vector<double> acc_mps2;
  std::vector<double> seat_force_n;
  // x, y, z per seat (seat-major) of the floor the model was driven by; empty from a sensor.
  std::vector<double> floor_acc_mps2;
  // Steps k .. k + steps - 1; acc_mps2, seat_force_n and floor_acc_mps2 are step-major.
  std::int64_t steps = 1;
  bool operator==(const body_response&) const = default;
};

// Evaluator → orchestrator: one figure of one scenario (e.g. a_w of the head at seat 3).
struct metric {
  std::string run;
  std::string scenario;
  std::string seat;
  std::string point;  // "seat", "pelvis", "chest", "head", "floor", ...
  std::string name;   // the metric: "a_w", "vdv", "mtvv", "crest_factor", ...
  double value = 0.0;
  std::string unit;  // "m/s^2", "m/s^1.75", ...
  bool operator==(const metric&) const = default;
};

// Orchestrator → every component: steps up to and including up_to_step may be published.
struct step_grant {
  std::string run;
  std::int64_t up_to_step = 0;
  bool operator==(const step_grant&) const = default;
};

// Component → orchestrator (key: component): step done, or a failure with a message.
struct step_report {
  std::string component;  // key
  std::string run;
  std::int64_t step = 0;
  std::int32_t status = 0;  // see step_status
  std::string message;
  bool operator==(const step_report&) const = default;
};

// work: sent once before `finished`, message = the component's own step work latency
// ("<p50_us> <p99_us> <max_us> <count>", see runtime::component_runtime::finish).
// clock: a live source's clock (message "OFFSET_NS DRIFT_PPM": its sample at device time t after
// its first arrived at OFFSET_NS + t·(1 + DRIFT_PPM·1e-6) on CLOCK_MONOTONIC; issue 25).
// progress: a live source's figures so far, now and then (message: its SensorSummary in text
// format, for `busride run --monitor`).
enum class step_status : std::int32_t {
  ok = 0,
  failed = 1,
  finished = 2,
  work = 3,
  clock = 4,
  progress = 5
};

// Component → everyone (key: component): who is there and in which state (TRANSIENT_LOCAL, so
// a late joiner still sees it).
struct announcement {
  std::string component;  // key
  std::string run;
  std::string kind;    // "road", "vehicle", "occupant", "evaluator", "sensor", "orchestrator"
  std::string vendor;  // "fast" or "cyclone"
  std::int64_t pid = 0;
  std::string state;  // "starting", "ready", "running", "finished", "failed"
  bool operator==(const announcement&) const = default;
};

// Orchestrator → components (TRANSIENT_LOCAL): the scenario to run, as configuration text.
struct scenario_assignment {
  std::string run;
  std::string scenario;
  std::string config_text;  // common::encode_run_setup: a RunSetup in protobuf text format
  std::int64_t step_ns = 0;
  std::int64_t steps = 0;
  bool operator==(const scenario_assignment&) const = default;
};

}  // namespace busride::dds
