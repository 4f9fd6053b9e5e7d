#pragma once
// How one scenario is laid out as separate processes (docs/time-and-lockstep.md, docs/dds.md):
// which components take part, how many readers and writers each endpoint must match before the
// start, and the exact form in which the orchestrator hands the run to every component
// (ScenarioAssignment: a busride.config.RunSetup, configs/schema/run_setup.proto, as text format).
// Shared by the orchestrator and the components, so both sides count endpoints the same way.
// No DDS here: only the description of a run.
#include <map>
#include <string>
#include <vector>

#include "busride/scenario/scenario.hpp"

namespace busride::common {

// A live sensor standing in for a component (issue 10): `--sensor KIND:TARGET=SOURCE`.
struct sensor_spec {
  std::string kind;    // "road" (in place of the road), "floor" (of the vehicle at a seat) or
                       // "body" (of the occupant model at a seat)
  std::string target;  // the seat; for the road both, left or right (the measured tracks)
  std::string source;  // the source URI (sensors/sensor_source.hpp), file paths absolute
  std::string column;  // floor: the acceleration channel (empty: per-seat default)
  bool beside_model = false;  // body: measured beside the occupant model, not in its place
  std::map<std::string, std::string> channels;  // body: point → the stream's column for it
  // body: point → tilt of its accelerometer from the vertical (degrees); a single-axis sensor
  // tilted by θ reads a·cos θ, so the reading is divided by cos θ (source study, table 4.2).
  std::map<std::string, double> tilt_deg;
  std::string id() const { return "sensor-" + kind + "-" + target; }
  std::string option() const { return "--sensor " + kind + ":" + target + "=" + source; }
};

// A topic written to a device at the step rate (`--output-to TOPIC:SEAT=SINK`), e.g. one seat's
// floor motion to drive a shaker.
struct output_spec {
  std::string topic;  // "road" (WheelInput), "floor" (FloorMotion) or "body" (BodyResponse)
  std::string seat;   // for the road: "both"
  std::string sink;   // the sink URI (sensors/sensor_source.hpp), file paths absolute
  std::string id() const { return "output-" + topic + "-" + seat; }
  std::string option() const { return "--output-to " + topic + ":" + seat + "=" + sink; }
};

enum class late_input { wait, hold, fail };
const char* to_string(late_input l);
late_input parse_late_input(const std::string& text);  // throws input_error naming --late-input

// Wall-clock pacing and what a run does when it cannot keep it (DCP's SRT / HRT classes).
struct realtime_setup {
  double factor = 0;  // > 0: step k is granted no earlier than t0 + k·h / factor; 0: off
  bool hard = false;  // a step later than its deadline + tolerance ends the run
  time_ns tolerance_ns = 1'000'000;
  late_input late = late_input::wait;
  time_ns input_timeout_ns = 5 * ns_per_second;  // silence of a live source that ends the run
  std::int64_t max_garbled = -1;                 // >= 0: more garbled lines end the run
  // Live sources (issue 25): step k is granted when each source's sample k has arrived (on the
  // source's clock, followed for drift) plus this margin.
  time_ns input_margin_ns = 2'000'000;
  int rt_priority = 0;  // > 0: SCHED_FIFO at this priority, memory locked (runtime/realtime.hpp)
  time_ns spin_ns = 0;  // > 0: the orchestrator busy-waits the last spin_ns before each grant
  // >= 0: every process of the run holds a CPU wake-up latency request of this many µs while it
  // runs (runtime::cpu_latency_request); < 0: none.
  int cpu_latency_us = -1;
};

// A tyre contact of the vehicle, relative to its CG (as vehicle::tyre_contact places it).
struct road_contact {
  std::string name;
  double x_m = 0;
  double y_m = 0;
};

// A scenario plus how the distributed run is laid out.
struct distributed_setup {
  scenario s;
  int grant_window = 1;
  bool timeseries = false;  // the orchestrator also collects floor + body series
  std::map<std::string, std::string> sensor_csv;  // seat → recorded floor acceleration CSV
  std::string sensor_column;                      // CSV column to replay (empty: per-seat default)
  std::vector<sensor_spec> sensors;               // live sensors (--sensor)
  std::vector<output_spec> outputs;               // device sinks (--output-to)
  realtime_setup realtime;
  // Facts of the models, filled by the orchestrator that loads them, so that a component needs
  // no other service's model (the road no vehicle, the vehicle and sinks no occupant FMU):
  std::vector<road_contact> contacts;    // the vehicle's tyre contacts, in its order
  std::vector<std::string> body_points;  // the occupant model's point names, in model order
  // What the vehicle stage removes per coupled seat: the occupant's translational mass when the
  // vehicle removes the coupled mass (vehicle::removes_coupled_mass), else 0.
  double coupled_mass_kg = 0;
  double seat_travel_limit_m = 0;  // the occupant model's seat travel limit (0: none)
  // Stages run as one process (--colocate): each group's kinds joined by '+' in chain order.
  std::vector<std::string> colocate;
};

// The stage kinds, in the order a chain steps them, and the kinds `--colocate` takes.
const std::vector<std::string>& stage_kinds();
// "vehicle,road" → "road+vehicle": a --colocate group in chain order. Throws input_error naming
// `option` for a kind that is not a stage, a repeated kind, or fewer than two kinds.
std::string colocation_group(const std::string& kinds, const std::string& option);
// The stage kinds of a process id or kind: "road+vehicle" → {road, vehicle}; "vehicle" →
// {vehicle}.
std::vector<std::string> kinds_of(const std::string& process);
// The process that runs a stage of `kind`: its --colocate group, or the kind itself.
std::string process_of(const distributed_setup& d, const std::string& kind);
// Whether the stage `consumer` takes input `topic` (a stage::topic name) at `seat` ("" for a
// topic without seats) from a stage of its own process, handed over directly, instead of from
// DDS: where the producer is co-located with it and no sensor stands in for it at that seat.
bool internal_input(const distributed_setup& d, const std::string& consumer,
                    const std::string& topic, const std::string& seat = "");

// Whether a sensor stands in for the vehicle's floor / the occupant's body response at `seat`.
bool floor_from_sensor(const distributed_setup& d, const std::string& seat);
bool body_from_sensor(const distributed_setup& d, const std::string& seat);
// The seats the occupant model integrates (those without a body sensor in its place).
std::vector<std::string> occupant_seats(const distributed_setup& d);
// The seats whose body sensor runs beside the model (--side-by-side): the evaluator compares the
// two there. Their measurements travel on topic::measured_body.
std::vector<std::string> measured_seats(const distributed_setup& d);
// The seats whose three-axis floor the evaluator rates (from floor_motion): where the occupant
// model runs on the vehicle model's floor (a floor sensor stands in with the vertical axis only;
// a body sensor in place of the model leaves that seat's floor unrated).
std::vector<std::string> floor_rated_seats(const distributed_setup& d);
// Whether the evaluator takes the floor it rates from the occupant's body responses, which carry
// the floor they were driven by in their batches (the cheap way for a sink: no floor sample per
// step to one more reader): where the evaluator runs apart from both the vehicle and the
// occupant. Beside the vehicle it takes the floor directly; beside the occupant alone, from
// floor_motion.
bool floor_relayed(const distributed_setup& d);
const sensor_spec* find_sensor(const distributed_setup& d, const std::string& id);
const output_spec* find_output(const distributed_setup& d, const std::string& id);

// The setup as a busride.config.RunSetup in protobuf text format: exact (doubles print with as
// many digits as round-trip needs, times are int64 ns).
std::string encode_run_setup(const distributed_setup& d);
// Throws input_error naming `where`, the line:column and the field on malformed text, and for a
// setup without the model facts or one validate() rejects.
distributed_setup decode_run_setup(const std::string& text, const std::string& where);
// Throws input_error for a layout the runtime cannot run (e.g. a sensor seat in two-way).
void validate(const distributed_setup& d);

// One process of a run: id is also its DDS participant name.
struct component_spec {
  std::string id;    // "road", "vehicle", "occupant", "evaluator", "sensor-<seat>", a group
  std::string kind;  // "road", "vehicle", "occupant", "evaluator", "sensor", "sink", a group
  std::string seat;  // sensors only
};
// In start order; a live sensor's id is sensor_spec::id(). The occupant is left out when every
// seat has a body sensor, and then the road and vehicle too unless the time series needs floors.
std::vector<component_spec> components_of(const distributed_setup& d);

// Readers each writer must match before the run starts, and writers each reader: those of
// processes other than `own` (the asking writer's or reader's process; in it, co-located stages
// hand their values over directly); a consumer that takes every item directly is none.
int expected_wheel_readers(const distributed_setup& d, const std::string& own = "");  // vehicle
// occupant, evaluator (+ series, sinks)
int expected_floor_readers(const distributed_setup& d, const std::string& own = "");
// evaluator (+ series, sinks)
int expected_body_readers(const distributed_setup& d, const std::string& own = "");
int expected_force_readers(const distributed_setup& d, const std::string& own = "");  // vehicle
// vehicle + one per sensor seat
int expected_floor_writers(const distributed_setup& d, const std::string& own = "");
// occupant + one per body sensor
int expected_body_writers(const distributed_setup& d, const std::string& own = "");

}  // namespace busride::common
