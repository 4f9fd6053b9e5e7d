#pragma once
// A recorded floor accelerometer replayed at a run's step rate: the stand-in for the vehicle at
// one seat (hardware in the loop from a recording). Acceleration only — an accelerometer gives no
// displacement — so the consumer must run in acceleration-input mode.
//
// Sample k of the run is sample k of the record (the record's own t0 is the run's t = 0). The
// record's rate must equal the run's rate; otherwise it is resampled linearly onto the run's grid
// when allowed, and `resampled` says so (a silent resample would change the metrics).
#include <filesystem>
#include <string>
#include <vector>

#include "busride/common/time.hpp"
#include "busride/evaluator/acceleration_csv.hpp"

namespace busride::sensors {

struct replay_options {
  std::string column;          // channel name; empty: "<seat>.floor.acc_z", else the only z channel
  bool allow_resample = true;  // a different record rate is resampled linearly (with a note)
};

class floor_replay {
 public:
  // Throws common::input_error naming the file (and line:column from the CSV reader) when the
  // record is unreadable, the channel is missing or ambiguous, or it is shorter than the run.
  floor_replay(const evaluator::acceleration_table& table, const std::string& seat,
               common::time_ns step_ns, common::step_index steps,
               const replay_options& options = {});
  static floor_replay from_csv(const std::filesystem::path& path, const std::string& seat,
                               common::time_ns step_ns, common::step_index steps,
                               const replay_options& options = {});

  // Floor acceleration at t_k, m/s² (k in 0..steps).
  double acceleration(common::step_index k) const;
  common::step_index steps() const { return static_cast<common::step_index>(acc_.size()) - 1; }
  const std::string& channel() const { return channel_; }
  const std::string& source() const { return source_; }  // the file path
  bool resampled() const { return resampled_; }
  double record_rate_hz() const { return record_rate_hz_; }

 private:
  std::vector<double> acc_;
  std::string channel_;
  std::string source_;
  bool resampled_ = false;
  double record_rate_hz_ = 0;
};

}  // namespace busride::sensors
