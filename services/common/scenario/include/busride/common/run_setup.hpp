#pragma once
// How one scenario is laid out as separate processes (DESIGN §1–3): which components take part,
// how many readers and writers each endpoint must match before the start, and the exact text
// form in which the orchestrator hands the scenario to every component (ScenarioAssignment).
// Shared by the orchestrator and the components, so both sides count endpoints the same way.
// No DDS here: only the description of a run.
#include <map>
#include <string>
#include <vector>

#include "busride/common/scenario.hpp"

namespace busride::common {

// A scenario plus how the distributed run is laid out.
struct distributed_setup {
  scenario s;
  int grant_window = 1;
  bool timeseries = false;  // the orchestrator also collects floor + body series
  std::map<std::string, std::string> sensor_csv;  // seat → recorded floor acceleration CSV
  std::string sensor_column;                      // CSV column to replay (empty: per-seat default)
};

// Exact text form (doubles as %.17g, times as int64 ns, the road as text-format protobuf).
std::string to_config_text(const distributed_setup& d);
// Throws input_error naming `where` and the line/field on malformed text.
distributed_setup from_config_text(const std::string& text, const std::string& where);
// Throws input_error for a layout the runtime cannot run (e.g. a sensor seat in two-way).
void validate(const distributed_setup& d);

// One process of a run: id is also its DDS participant name.
struct component_spec {
  std::string id;    // "road", "vehicle", "occupant", "evaluator", "sensor-<seat>"
  std::string kind;  // "road", "vehicle", "occupant", "evaluator", "sensor"
  std::string seat;  // sensors only
};
std::vector<component_spec> components_of(const distributed_setup& d);

// Remote readers each writer must match before the run starts.
int expected_wheel_readers(const distributed_setup& d);  // vehicle
int expected_floor_readers(const distributed_setup& d);  // occupant (+ orchestrator series)
int expected_body_readers(const distributed_setup& d);   // evaluator (+ orchestrator series)
int expected_floor_writers(const distributed_setup& d);  // vehicle + one per sensor seat

}  // namespace busride::common
