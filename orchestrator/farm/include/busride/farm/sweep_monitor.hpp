#pragma once
// What `busride sweep --monitor` shows: the scenarios done, running and failed with the ETA,
// each worker's throughput, the comfort table and map filling in with every finished scenario,
// links to each one's plots (the monitor's /scenario page, on the scenario's own files), and in
// /api/state `results`: the rows of results.csv so far.
#include <map>
#include <string>
#include <vector>

#include "busride/farm/study.hpp"
#include "busride/farm/sweep.hpp"
#include "busride/monitor/monitor.hpp"

namespace busride::orchestration {

class sweep_monitor_feed {
 public:
  // Serves the scenario folders of `out` at /files/ (before server.start()); the scenarios of
  // `selection` already finished (a resumed sweep) are shown at once.
  sweep_monitor_feed(monitor::server& server, const study& st, const std::filesystem::path& out,
                     const std::vector<std::size_t>& selection);
  void launched(const sweep_progress& p);
  void progress(const sweep_progress& p);
  // The sweep's end: results as results.csv has them.
  void complete(const sweep_outcome& outcome);

 private:
  void add_results(const config::Results& r);
  void publish(const sweep_progress& p, const std::string& status);

  monitor::server& server_;
  const study& st_;
  std::filesystem::path out_;
  std::map<std::string, std::size_t> index_;  // scenario id → index into st.scenarios
  nlohmann::json results_ = nlohmann::json::array();
  nlohmann::json finished_ = nlohmann::json::array();
  nlohmann::json seat_positions_ = nlohmann::json::object();
  std::vector<std::string> failures_;
  std::string map_point_;
  sweep_progress last_;
};

}  // namespace busride::orchestration
