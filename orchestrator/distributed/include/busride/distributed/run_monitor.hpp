#pragma once
// What `busride run --monitor` shows, fed from the orchestrator's thread: the floor and body rows
// as the run streams them (a time-series sink), rated as they come (running ISO 2631-1 figures
// of the same metrics as metrics.csv), and every 50 ms a frame offered to the monitor server
// without waiting for it (monitor::server::try_publish; a frame the server cannot take now keeps
// its rows for the next offer).
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "busride/chain/timeseries.hpp"
#include "busride/dds/topics.hpp"
#include "busride/evaluator/evaluator_stage.hpp"
#include "busride/monitor/monitor.hpp"
#include "busride/runtime/lockstep.hpp"
#include "busride/scenario/run_setup.hpp"
#include "run_summary.pb.h"

namespace busride::orchestration {

class run_monitor_feed final : public timeseries_sink {
 public:
  // Shows status "starting" at once (before server.start(): no client sees an empty state).
  explicit run_monitor_feed(monitor::server& server);

  // The run as it will go (run_distributed, before any process starts): status "starting".
  void attach(const common::distributed_setup& d, const std::string& run_id);
  // The rows of the run (timeseries_sink): columns as chain::signal_names names them.
  void begin(const std::vector<std::string>& names) override;
  void row(common::time_ns t, std::span<const double> values) override;
  // On every wake-up of the orchestrator: offers a frame every 50 ms; never blocks.
  void tick(const runtime::coordinator& co);
  // Every step is done: the grant latency of the whole run, for complete().
  void stepped(const runtime::coordinator& co);
  // The run's end (after metrics.csv is written): its metrics (equal to metrics.csv) and
  // summary, or its error. Waits for the server's lock (off the step path).
  void complete(const std::vector<dds::metric>& metrics, const config::RunSummary& summary);
  void failed(const std::string& error, const config::RunSummary& summary);

 private:
  struct offer;  // what one frame shows, copied on the orchestrator's thread (run_monitor.cpp)
  nlohmann::json base_state(const std::string& status) const;
  void add_latency(nlohmann::json& state, const runtime::coordinator& co) const;

  monitor::server& server_;
  std::string run_id_, scenario_;
  std::vector<std::string> seats_, floor_seats_;
  common::step_index steps_ = 0;
  common::time_ns step_ns_ = 1;
  double realtime_factor_ = 0;
  evaluator::weighting body_weighting_ = evaluator::weighting::wk;
  double fs_hz_ = 1000;

  // Columns of a row: per seat its floor x, y, z and its body points' z.
  struct seat_columns {
    std::string seat;
    int floor_x = -1, floor_y = -1, floor_z = -1;
    std::vector<std::pair<std::string, int>> points;  // (point, column)
    std::optional<evaluator::floor_rating> floor;
    std::vector<evaluator::channel_accumulator> body;
  };
  std::vector<seat_columns> columns_;
  std::vector<int> plotted_;      // the columns plotted: each seat's floor z and body points
  common::step_index every_ = 1;  // decimation of the plot (about 100 rows per second)
  common::step_index rows_seen_ = 0;
  common::step_index last_step_ = -1;
  bool rating_ok_ = true;  // false once a value could not be rated (the evaluator will say why)

  nlohmann::json final_latency_;
  nlohmann::json running_metrics_json() const;
  nlohmann::json offer_base_;                                      // the facts every offer repeats
  std::shared_ptr<const std::vector<seat_columns>> columns_copy_;  // the offers' accumulators
  std::uint64_t ticks_ = 0;
  // Per live sensor: its last progress text and that text as shown.
  std::vector<std::pair<std::string, std::pair<std::string, nlohmann::json>>> sensors_;
  monitor::frame pending_;
  std::chrono::steady_clock::time_point last_offer_{};
};

}  // namespace busride::orchestration
