// The live monitor's view of a sweep (sweep_monitor.hpp).
#include "busride/farm/sweep_monitor.hpp"

#include <fmt/format.h>

#include <set>

#include "busride/farm/results.hpp"
#include "busride/report/report.hpp"
#include "busride/vehicle/vehicle_model.hpp"

namespace busride::orchestration {

sweep_monitor_feed::sweep_monitor_feed(monitor::server& server, const study& st,
                                       const std::filesystem::path& out,
                                       const std::vector<std::size_t>& selection)
    : server_(server), st_(st), out_(out) {
  std::filesystem::create_directories(out / "scenarios");
  server_.mount("/files/scenarios", out / "scenarios");
  std::set<std::pair<std::string, std::string>> layouts;
  for (std::size_t i = 0; i < st.scenarios.size(); ++i) {
    const auto& cell = st.scenarios[i];
    index_[cell.spec.id] = i;
    if (map_point_.empty() && !cell.points.empty()) map_point_ = cell.points.front();
    if (std::find(cell.points.begin(), cell.points.end(), "seat") != cell.points.end())
      map_point_ = "seat";
    if (!layouts.insert({cell.spec.vehicle, cell.spec.seat_layout}).second) continue;
    // The seats where the study's vehicles carry them, for the comfort map.
    const auto model = vehicle::vehicle_model::load(cell.spec.vehicle);
    for (const auto& m : vehicle::load_seat_layout(cell.spec.seat_layout, model))
      if (!seat_positions_.contains(m.id)) seat_positions_[m.id] = {{"x_m", m.x_m}, {"y_m", m.y_m}};
  }
  const results_layout layout{out};
  std::vector<std::size_t> done;
  for (const auto i : selection)
    if (scenario_finished(layout, st.scenarios[i])) done.push_back(i);
  if (!done.empty()) add_results(collect_results(st, layout, done));
  last_.total = selection.size();
  last_.done = last_.skipped = done.size();
  publish(last_, "starting");
}

void sweep_monitor_feed::add_results(const config::Results& results) {
  for (const auto& r : results.results()) {
    finished_.push_back(r.id());
    for (const auto& m : r.metrics()) {
      // The numbers as results.csv prints them (speed %g, value %.9g), so the rows are that
      // file's rows.
      const double value = std::stod(fmt::format("{:.9g}", m.value()));
      nlohmann::json row{
          {"scenario", r.id()},     {"sweep", r.sweep()},
          {"road", r.road()},       {"speed_kmh", std::stod(fmt::format("{:g}", r.speed_kmh()))},
          {"vehicle", r.vehicle()}, {"occupant", r.occupant()},
          {"seat", m.seat()},       {"point", m.point()},
          {"metric", m.metric()},   {"value", value},
          {"unit", m.unit()}};
      if (m.metric() == "a_w") row["colour"] = comfort_band_colour(m.value());
      results_.push_back(std::move(row));
    }
  }
}

void sweep_monitor_feed::launched(const sweep_progress& p) {
  publish(p, "running");
}

void sweep_monitor_feed::progress(const sweep_progress& p) {
  if (p.last_ok && !p.last.empty()) {
    const auto it = index_.find(p.last);
    if (it != index_.end()) add_results(collect_results(st_, results_layout{out_}, {it->second}));
  }
  publish(p, "running");
}

void sweep_monitor_feed::publish(const sweep_progress& p, const std::string& status) {
  last_ = p;
  nlohmann::json workers = nlohmann::json::array();
  for (std::size_t w = 0; w < p.worker_done.size(); ++w) {
    const double per_minute =
        p.elapsed_s > 0 ? 60.0 * static_cast<double>(p.worker_done[w]) / p.elapsed_s : 0.0;
    workers.push_back({{"worker", w},
                       {"done", p.worker_done[w]},
                       {"per_minute", per_minute},
                       {"running", w < p.worker_running.size() ? p.worker_running[w] : ""}});
  }
  std::map<std::string, std::pair<double, int>> sums;  // seat → (Σ a_w, scenarios)
  for (const auto& r : results_)
    if (r["metric"] == "a_w" && r["point"] == map_point_) {
      auto& s = sums[r["seat"].get<std::string>()];
      s.first += r["value"].get<double>();
      ++s.second;
    }
  nlohmann::json map = nlohmann::json::array();
  for (const auto& [seat, s] : sums) {
    if (!seat_positions_.contains(seat)) continue;
    const double mean = s.first / s.second;
    map.push_back({{"seat", seat},
                   {"x_m", seat_positions_[seat]["x_m"]},
                   {"y_m", seat_positions_[seat]["y_m"]},
                   {"a_w", mean},
                   {"scenarios", s.second},
                   {"colour", comfort_band_colour(mean)}});
  }
  nlohmann::json state{{"kind", "sweep"},
                       {"study", st_.name},
                       {"status", status},
                       {"scenarios_total", p.total},
                       {"scenarios_done", p.done},
                       {"scenarios_skipped", p.skipped},
                       {"scenarios_failed", p.failed},
                       {"scenarios_running", p.running},
                       {"elapsed_s", p.elapsed_s},
                       {"eta_s", p.eta_s},
                       {"workers", std::move(workers)},
                       {"finished", finished_},
                       {"map_point", map_point_},
                       {"comfort_map", std::move(map)},
                       {"failures", failures_},
                       {"results", results_}};
  monitor::frame f;
  f.state = std::move(state);
  server_.publish(std::move(f));
}

void sweep_monitor_feed::complete(const sweep_outcome& outcome) {
  results_ = nlohmann::json::array();
  finished_ = nlohmann::json::array();
  add_results(outcome.results);
  failures_ = outcome.failures;
  auto p = last_;
  p.running = 0;
  p.eta_s = 0;
  p.elapsed_s = outcome.wall_s;
  publish(p, outcome.interrupted ? "failed" : outcome.failed > 0 ? "failed" : "complete");
}

}  // namespace busride::orchestration
