// The live monitor's view of a distributed run (run_monitor.hpp).
#include "busride/distributed/run_monitor.hpp"

#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>

#include "busride/report/report.hpp"

namespace busride::orchestration {
namespace {

constexpr auto offer_period = std::chrono::milliseconds(50);  // 20 frames a second
// Upper edges (µs) of the latency histogram's bars.
constexpr double latency_edges_us[] = {10,   20,   50,    100,   200,   500,    1000,
                                       2000, 5000, 10000, 20000, 50000, 100000, 1e6};

nlohmann::json metric_json(const std::string& seat, const std::string& point,
                           const std::string& metric, double value, const std::string& unit) {
  nlohmann::json m{
      {"seat", seat}, {"point", point}, {"metric", metric}, {"value", value}, {"unit", unit}};
  if (metric == "a_w" || metric == "a_wz") m["colour"] = comfort_band_colour(value);
  return m;
}

nlohmann::json sensor_json(const config::SensorSummary& x) {
  return {{"component", x.component()},
          {"input_age_p50_us", x.input_age().p50_us()},
          {"input_age_p99_us", x.input_age().p99_us()},
          {"input_age_max_us", x.input_age().max_us()},
          {"lines", x.lines_received()},
          {"garbled", x.lines_garbled()},
          {"dropped", x.lines_dropped()},
          {"held", x.held_steps()},
          {"late", x.late_steps()}};
}

int column_of(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

}  // namespace

run_monitor_feed::run_monitor_feed(monitor::server& server) : server_(server) {
  monitor::frame f;
  f.state = base_state("starting");
  server_.publish(std::move(f));
}

void run_monitor_feed::attach(const common::distributed_setup& d, const std::string& run_id) {
  run_id_ = run_id;
  scenario_ = d.s.id;
  seats_ = d.s.seats;
  floor_seats_ = common::floor_rated_seats(d);
  steps_ = d.s.steps();
  step_ns_ = d.s.step_ns;
  fs_hz_ = 1e9 / static_cast<double>(d.s.step_ns);
  realtime_factor_ = d.realtime.factor;
  for (const auto& l : d.sensors)
    sensors_.emplace_back(l.id(), std::pair<std::string, nlohmann::json>{});
  body_weighting_ = evaluator::body_weighting_of(d.s);
  every_ = std::max<common::step_index>(1, 10'000'000 / d.s.step_ns);  // 10 ms
  monitor::frame f;
  f.state = base_state("starting");
  server_.publish(std::move(f));
}

void run_monitor_feed::begin(const std::vector<std::string>& names) {
  columns_.clear();
  plotted_.clear();
  std::vector<std::string> plotted_names;
  for (const auto& seat : seats_) {
    seat_columns c;
    c.seat = seat;
    c.floor_x = column_of(names, seat + ".floor.acc_x");
    c.floor_y = column_of(names, seat + ".floor.acc_y");
    c.floor_z = column_of(names, seat + ".floor.acc_z");
    const std::string prefix = seat + ".";
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto& n = names[i];
      if (!n.starts_with(prefix) || !n.ends_with(".acc_z") || n == seat + ".floor.acc_z") continue;
      c.points.emplace_back(n.substr(prefix.size(), n.size() - prefix.size() - 6),
                            static_cast<int>(i));
    }
    if (c.floor_z >= 0) {
      plotted_.push_back(c.floor_z);
      plotted_names.push_back(seat + ".floor.acc_z");
    }
    for (const auto& [point, col] : c.points) {
      plotted_.push_back(col);
      plotted_names.push_back(seat + "." + point + ".acc_z");
    }
    try {
      if (std::find(floor_seats_.begin(), floor_seats_.end(), seat) != floor_seats_.end() &&
          c.floor_x >= 0 && c.floor_y >= 0 && c.floor_z >= 0)
        c.floor.emplace(fs_hz_);
      for (std::size_t p = 0; p < c.points.size(); ++p)
        c.body.emplace_back(fs_hz_, body_weighting_);
    } catch (const std::exception&) {
      rating_ok_ = false;  // a rate the weightings do not take: the evaluator reports it
    }
    columns_.push_back(std::move(c));
  }
  server_.set_series(std::move(plotted_names), 10.0);
}

void run_monitor_feed::row(common::time_ns t, std::span<const double> values) {
  const common::step_index k = t / step_ns_;
  last_step_ = k;
  if (rating_ok_) {
    try {
      for (auto& c : columns_) {
        if (c.floor) c.floor->add(values[c.floor_x], values[c.floor_y], values[c.floor_z]);
        for (std::size_t p = 0; p < c.body.size(); ++p) c.body[p].add(values[c.points[p].second]);
      }
    } catch (const std::exception&) {
      rating_ok_ = false;  // a non-finite value: the evaluator fails the run naming it
    }
  }
  if (rows_seen_++ % every_ == 0) {
    std::vector<double> r;
    r.reserve(plotted_.size() + 1);
    r.push_back(static_cast<double>(t) / 1e9);
    for (const int col : plotted_) r.push_back(values[col]);
    pending_.rows.push_back(std::move(r));
  }
}

// The running ratings of every seat's channels (the evaluator's own accumulators and rows).
nlohmann::json rate_columns(const auto& columns) {
  nlohmann::json out = nlohmann::json::array();
  try {
    for (const auto& c : columns) {
      for (std::size_t p = 0; p < c.body.size(); ++p) {
        if (c.body[p].samples() < 2) continue;
        for (const auto& m : evaluator::rate_body_point(c.seat, c.points[p].first, c.body[p]))
          out.push_back(metric_json(m.seat, m.point, m.metric, m.value, m.unit));
      }
      if (c.floor && !c.body.empty() && c.body.front().samples() >= 2)
        for (const auto& m : c.floor->rate(c.seat))
          out.push_back(metric_json(m.seat, m.point, m.metric, m.value, m.unit));
    }
  } catch (const std::exception&) {
    // Too few samples yet for a figure: the next frame has them.
  }
  return out;
}

nlohmann::json run_monitor_feed::running_metrics_json() const {
  return rating_ok_ ? rate_columns(columns_) : nlohmann::json::array();
}

// What one offer shows, as numbers and copies of the accumulators taken on the orchestrator's
// thread; state() rates them and builds the JSON on an HTTP thread (monitor::frame::make_state):
// that work, done on the orchestrator's thread between two grants, is what an offer costs most.
struct run_monitor_feed::offer {
  nlohmann::json base;  // kind, run, scenario, steps, step_s, realtime_factor (made once)
  common::step_index step = 0, granted = 0;
  std::shared_ptr<const std::vector<seat_columns>> columns;  // shared by the offers of 200 ms
  bool rating_ok = true;
  double p50_us = 0, p99_us = 0, max_us = 0;
  std::uint64_t count = 0;
  std::vector<std::uint64_t> below;  // latencies below each of latency_edges_us
  std::int64_t overruns = 0;
  std::optional<double> worst_lateness_ms;
  std::vector<nlohmann::json> sensors;

  nlohmann::json state() const {
    nlohmann::json s = base;
    s["status"] = "running";
    s["step"] = step;
    s["granted"] = granted;
    s["metrics"] = rating_ok && columns ? rate_columns(*columns) : nlohmann::json::array();
    nlohmann::json histogram = nlohmann::json::array();
    std::uint64_t last = 0;
    for (std::size_t i = 0; i < below.size(); ++i) {
      histogram.push_back({{"upper_us", latency_edges_us[i]}, {"count", below[i] - last}});
      last = below[i];
    }
    if (count > last) histogram.push_back({{"upper_us", nullptr}, {"count", count - last}});
    s["latency"] = {{"p50_us", p50_us},
                    {"p99_us", p99_us},
                    {"max_us", max_us},
                    {"count", count},
                    {"histogram", std::move(histogram)}};
    s["overruns"] = overruns;
    if (worst_lateness_ms) s["worst_lateness_ms"] = *worst_lateness_ms;
    s["sensors"] = sensors;
    return s;
  }
};

nlohmann::json run_monitor_feed::base_state(const std::string& status) const {
  return {{"kind", "run"},
          {"run", run_id_},
          {"scenario", scenario_},
          {"status", status},
          {"step", std::max<common::step_index>(0, last_step_)},
          {"steps", steps_},
          {"step_s", static_cast<double>(step_ns_) / 1e9},
          {"realtime_factor", realtime_factor_},
          {"metrics", nlohmann::json::array()},
          {"latency", {{"p50_us", 0.0}, {"p99_us", 0.0}, {"max_us", 0.0}}},
          {"overruns", 0},
          {"sensors", nlohmann::json::array()}};
}

void run_monitor_feed::add_latency(nlohmann::json& state, const runtime::coordinator& co) const {
  const auto& l = co.latency();
  nlohmann::json histogram = nlohmann::json::array();
  std::uint64_t below = 0;
  for (const double edge : latency_edges_us) {
    const std::uint64_t n = l.count_below_us(edge);
    histogram.push_back({{"upper_us", edge}, {"count", n - below}});
    below = n;
  }
  if (l.count() > below) histogram.push_back({{"upper_us", nullptr}, {"count", l.count() - below}});
  state["latency"] = {{"p50_us", l.quantile_us(0.50)},
                      {"p99_us", l.quantile_us(0.99)},
                      {"max_us", l.max_us()},
                      {"count", l.count()},
                      {"histogram", std::move(histogram)}};
  state["overruns"] = co.overruns();
  if (realtime_factor_ > 0 && l.count() > 0)
    state["worst_lateness_ms"] = static_cast<double>(co.max_lateness_ns()) / 1e6;
}

void run_monitor_feed::stepped(const runtime::coordinator& co) {
  nlohmann::json state;
  add_latency(state, co);
  final_latency_ = std::move(state["latency"]);
}

void run_monitor_feed::tick(const runtime::coordinator& co) {
  const auto now = std::chrono::steady_clock::now();
  if (now - last_offer_ < offer_period) return;
  last_offer_ = now;
  if (offer_base_.is_null()) {
    offer_base_ = base_state("running");
    for (const char* k : {"status", "step", "metrics", "latency", "overruns", "sensors"})
      offer_base_.erase(k);
  }
  auto o = std::make_shared<offer>();
  o->base = offer_base_;
  o->step = std::max<common::step_index>(0, last_step_);
  o->granted = co.granted();
  // The accumulators (their running windows: kilobytes each) are copied five times a second;
  // the offers in between show the same ratings.
  if (!columns_copy_ || ticks_++ % 4 == 0)
    columns_copy_ = std::make_shared<const std::vector<seat_columns>>(columns_);
  o->columns = columns_copy_;
  o->rating_ok = rating_ok_;
  const auto& l = co.latency();
  o->p50_us = l.quantile_us(0.50);
  o->p99_us = l.quantile_us(0.99);
  o->max_us = l.max_us();
  o->count = l.count();
  for (const double edge : latency_edges_us) o->below.push_back(l.count_below_us(edge));
  o->overruns = co.overruns();
  if (realtime_factor_ > 0 && l.count() > 0)
    o->worst_lateness_ms = static_cast<double>(co.max_lateness_ns()) / 1e6;
  for (auto& [id, cached] : sensors_) {
    // A live source's figures so far, from its last progress report (parsed when it changes).
    const auto& text = co.progress_message(id);
    if (text != cached.first) {
      cached.first = text;
      config::SensorSummary summary;
      if (google::protobuf::TextFormat::ParseFromString(text, &summary))
        cached.second = sensor_json(summary);
    }
    if (!cached.second.is_null()) o->sensors.push_back(cached.second);
  }
  pending_.make_state = [o] { return o->state(); };
  server_.try_publish(pending_);  // when busy: the rows wait for the next offer
}

namespace {
nlohmann::json summary_latency(const config::RunSummary& s) {
  const auto& l = s.step_latency();
  return {
      {"p50_us", l.p50_us()}, {"p99_us", l.p99_us()}, {"max_us", l.max_us()}, {"count", l.count()}};
}
nlohmann::json sensors_json(const config::RunSummary& s) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& x : s.sensors()) out.push_back(sensor_json(x));
  return out;
}
}  // namespace

void run_monitor_feed::complete(const std::vector<dds::metric>& metrics,
                                const config::RunSummary& summary) {
  monitor::frame f;
  f.rows = std::move(pending_.rows);
  f.state = base_state("complete");
  f.state["step"] = steps_;
  nlohmann::json m = nlohmann::json::array();
  for (const auto& x : metrics) m.push_back(metric_json(x.seat, x.point, x.name, x.value, x.unit));
  f.state["metrics"] = std::move(m);
  if (final_latency_.is_null()) {
    f.state["latency"] = summary_latency(summary);
  } else {
    f.state["latency"] = final_latency_;
  }
  f.state["overruns"] = summary.overruns();
  if (realtime_factor_ > 0) f.state["worst_lateness_ms"] = summary.max_lateness_ms();
  f.state["sensors"] = sensors_json(summary);
  f.state["wall_s"] = summary.wall_s();
  server_.publish(std::move(f));
}

void run_monitor_feed::failed(const std::string& error, const config::RunSummary& summary) {
  monitor::frame f;
  f.rows = std::move(pending_.rows);
  f.state = base_state("failed");
  f.state["error"] = error;
  f.state["metrics"] = running_metrics_json();
  f.state["latency"] = summary_latency(summary);
  f.state["overruns"] = summary.overruns();
  f.state["sensors"] = sensors_json(summary);
  server_.publish(std::move(f));
}

}  // namespace busride::orchestration
