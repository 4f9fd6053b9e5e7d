#pragma once
// A floor sensor's step function for one run: the recorded floor acceleration of one seat at t_k,
// on the run's step grid. The sensor process (sensors/component) publishes it in place of the
// vehicle for that seat; the orchestrator builds one first to reject a bad record before it
// spawns anything. No DDS.
#include <filesystem>
#include <string>

#include "busride/scenario/scenario.hpp"
#include "busride/sensors/floor_replay.hpp"

namespace busride::sensors {

class floor_sensor_stage {
 public:
  // Throws common::input_error naming the file (line:column) for a bad or too short record.
  floor_sensor_stage(const common::scenario& s, const std::string& seat,
                     const std::filesystem::path& csv, const std::string& column);
  // Floor acceleration at t_k, m/s² (k in 0..steps of the scenario).
  double acceleration(common::step_index k) const { return replay_.acceleration(k); }
  const floor_replay& replay() const { return replay_; }
  // What a user must know about the record (a resample to the run's rate), empty if nothing.
  std::string note() const;

 private:
  floor_replay replay_;
  double run_rate_hz_;
};

}  // namespace busride::sensors
