#include "busride/component/seat_samples.hpp"

#include <algorithm>
#include <initializer_list>
#include <stdexcept>

#include "busride/common/error.hpp"

namespace busride::component {
namespace {

void check_length(std::size_t n, std::size_t seats, const char* topic, const char* field,
                  std::int64_t k, const std::string& source) {
  if (n != seats)
    throw std::runtime_error(std::string(topic) + " step " + std::to_string(k) + " from '" +
                             source + "': " + std::to_string(seats) + " seats but " +
                             std::to_string(n) + " values of " + field);
}

// The steps a sample holds (>= 1; a probe is one step).
std::size_t steps_of(std::int64_t steps, const char* topic, std::int64_t k,
                     const std::string& source) {
  if (steps < 1 || steps > max_steps_per_sample)
    throw std::runtime_error(std::string(topic) + " step " + std::to_string(k) + " from '" +
                             source + "': it says it holds " + std::to_string(steps) +
                             " steps (1 to " + std::to_string(max_steps_per_sample) + ")");
  return static_cast<std::size_t>(steps);
}

// Room in a taken sample's per-step vectors for the most steps a sample may hold, `per_step`
// values each: the reader takes every sample into the same one, so a longer batch later (a lag
// under load) allocates nothing (issue 25).
void reserve_steps(std::size_t per_step, std::initializer_list<std::vector<double>*> vectors) {
  const auto most = per_step * static_cast<std::size_t>(max_steps_per_sample);
  for (auto* v : vectors)
    if (v->capacity() < most) v->reserve(most);
}

}  // namespace

void file_seats(dds::floor_motion& s, runtime::step_inbox<seat_floor>& in) {
  const auto n = s.seat.size();
  reserve_steps(n, {&s.z_m, &s.z_dot_mps, &s.z_ddot_mps2, &s.x_ddot_mps2, &s.y_ddot_mps2});
  const auto steps = steps_of(s.steps, "FloorMotion", s.k, s.source);
  const auto values = n * steps;
  check_length(s.z_m.size(), values, "FloorMotion", "z_m (steps × seats)", s.k, s.source);
  check_length(s.z_dot_mps.size(), values, "FloorMotion", "z_dot_mps", s.k, s.source);
  check_length(s.z_ddot_mps2.size(), values, "FloorMotion", "z_ddot_mps2", s.k, s.source);
  check_length(s.x_ddot_mps2.size(), values, "FloorMotion", "x_ddot_mps2", s.k, s.source);
  check_length(s.y_ddot_mps2.size(), values, "FloorMotion", "y_ddot_mps2", s.k, s.source);
  for (std::size_t st = 0; st < steps; ++st)
    for (std::size_t i = 0; i < n; ++i) {
      const auto v = st * n + i;
      in.put(s.seat[i], s.k + static_cast<std::int64_t>(st),
             {s.z_m[v], s.z_dot_mps[v], s.z_ddot_mps2[v], s.displacement_valid, s.x_ddot_mps2[v],
              s.y_ddot_mps2[v]});
    }
}

void file_steps(dds::wheel_input& s, runtime::step_inbox<dds::wheel_input>& in,
                common::time_ns step_ns, dds::wheel_input& one) {
  const auto steps = steps_of(s.steps, "WheelInput", s.k, "road");
  reserve_steps(s.elevation_m.size() / steps, {&s.elevation_m, &s.elevation_rate_mps});
  if (s.steps == 1) {
    in.put("", s.k, s);
    return;
  }
  const auto contacts = s.elevation_m.size() / steps;
  check_length(s.elevation_m.size(), contacts * steps, "WheelInput",
               "elevation_m (steps × contacts)", s.k, "road");
  check_length(s.elevation_rate_mps.size(), contacts * steps, "WheelInput",
               "elevation_rate_mps (steps × contacts)", s.k, "road");
  for (std::size_t st = 0; st < steps; ++st) {
    one.run = s.run;
    one.k = s.k + static_cast<std::int64_t>(st);
    one.time_ns = common::step_time(one.k, step_ns);
    const auto from = static_cast<std::ptrdiff_t>(st * contacts);
    const auto to = from + static_cast<std::ptrdiff_t>(contacts);
    one.elevation_m.assign(s.elevation_m.begin() + from, s.elevation_m.begin() + to);
    one.elevation_rate_mps.assign(s.elevation_rate_mps.begin() + from,
                                  s.elevation_rate_mps.begin() + to);
    one.steps = 1;
    in.put("", one.k, one);
  }
}

void file_seats(dds::seat_force& s, runtime::step_inbox<double>& in) {
  check_length(s.force_n.size(), s.seat.size(), "SeatForce", "force_n", s.k, "occupant");
  for (std::size_t i = 0; i < s.seat.size(); ++i) in.put(s.seat[i], s.k, s.force_n[i]);
}

body_filer::body_filer(std::vector<std::string> points) : points_(std::move(points)) {}

void body_filer::operator()(dds::body_response& s, runtime::step_inbox<seat_body>& in) {
  const auto steps = steps_of(s.steps, "BodyResponse", s.k, s.source);
  const auto n = s.seat.size();
  const auto m = s.point.size();
  check_length(s.acc_mps2.size(), steps * n * m, "BodyResponse",
               "acc_mps2 (steps × seats × points)", s.k, s.source);
  check_length(s.seat_force_n.size(), steps * n, "BodyResponse", "seat_force_n (steps × seats)",
               s.k, s.source);
  const bool with_floor = !s.floor_acc_mps2.empty();
  reserve_steps(n * m, {&s.acc_mps2});
  reserve_steps(n, {&s.seat_force_n});
  if (with_floor) reserve_steps(3 * n, {&s.floor_acc_mps2});
  if (with_floor)
    check_length(s.floor_acc_mps2.size(), steps * 3 * n, "BodyResponse",
                 "floor_acc_mps2 (steps × seats × 3)", s.k, s.source);
  if (last_ >= maps_.size() || maps_[last_].first != s.point) {
    last_ = 0;
    while (last_ < maps_.size() && maps_[last_].first != s.point) ++last_;
  }
  if (last_ == maps_.size()) {  // a list of points not seen before: map it once
    std::vector<std::size_t> index;
    for (const auto& want : points_) {
      const auto it = std::find(s.point.begin(), s.point.end(), want);
      if (it == s.point.end()) {
        std::string has;
        for (const auto& p : s.point) has += (has.empty() ? "" : ", ") + p;
        throw common::input_error("BodyResponse from '" + s.source + "'",
                                  "has no point '" + want + "' (it has: " + has + ")");
      }
      index.push_back(static_cast<std::size_t>(it - s.point.begin()));
    }
    maps_.emplace_back(s.point, std::move(index));
  }
  const auto& index = maps_[last_].second;
  auto& b = one_;
  for (std::size_t st = 0; st < steps; ++st)
    for (std::size_t i = 0; i < n; ++i) {
      const auto v = st * n + i;  // this seat at this step
      b.acc_mps2.clear();
      for (const auto j : index) b.acc_mps2.push_back(s.acc_mps2[v * m + j]);
      b.seat_force_n = s.seat_force_n[v];
      b.has_floor = with_floor;
      if (with_floor)
        for (std::size_t a = 0; a < 3; ++a) b.floor_acc_mps2[a] = s.floor_acc_mps2[3 * v + a];
      in.put(s.seat[i], s.k + static_cast<std::int64_t>(st), b);
    }
}

dds::floor_motion floor_sample(const std::string& run, const std::string& source,
                               const std::vector<std::string>& seats, bool displacement_valid) {
  dds::floor_motion s;
  s.run = run;
  s.source = source;
  s.displacement_valid = displacement_valid;
  s.seat = seats;
  s.z_m.assign(seats.size(), 0.0);
  s.z_dot_mps.assign(seats.size(), 0.0);
  s.z_ddot_mps2.assign(seats.size(), 0.0);
  s.x_ddot_mps2.assign(seats.size(), 0.0);
  s.y_ddot_mps2.assign(seats.size(), 0.0);
  return s;
}

dds::seat_force force_sample(const std::string& run, const std::vector<std::string>& seats) {
  dds::seat_force s;
  s.run = run;
  s.seat = seats;
  s.force_n.assign(seats.size(), 0.0);
  return s;
}

dds::body_response body_sample(const std::string& run, const std::string& source,
                               const std::vector<std::string>& points,
                               const std::vector<std::string>& seats, bool with_floor) {
  dds::body_response s;
  s.run = run;
  s.source = source;
  s.point = points;
  s.seat = seats;
  s.acc_mps2.assign(seats.size() * points.size(), 0.0);
  s.seat_force_n.assign(seats.size(), 0.0);
  if (with_floor) s.floor_acc_mps2.assign(3 * seats.size(), 0.0);
  return s;
}

namespace {
void start_step(std::int64_t& steps, std::int64_t& first, std::int64_t& time_ns,
                common::step_index k, common::time_ns step_ns) {
  if (steps == 0) {
    first = k;
    time_ns = common::step_time(k, step_ns);
  } else if (k != first + steps) {
    throw std::logic_error("add_step: step " + std::to_string(k) + " after steps " +
                           std::to_string(first) + ".." + std::to_string(first + steps - 1));
  }
  ++steps;
}
}  // namespace

void clear_steps(dds::floor_motion& s) {
  s.steps = 0;
  for (auto* v : {&s.z_m, &s.z_dot_mps, &s.z_ddot_mps2, &s.x_ddot_mps2, &s.y_ddot_mps2}) v->clear();
}

void clear_steps(dds::body_response& s) {
  s.steps = 0;
  for (auto* v : {&s.acc_mps2, &s.seat_force_n, &s.floor_acc_mps2}) v->clear();
}

void clear_steps(dds::wheel_input& s) {
  s.steps = 0;
  s.elevation_m.clear();
  s.elevation_rate_mps.clear();
}

std::size_t add_step(dds::floor_motion& s, common::step_index k, common::time_ns step_ns) {
  start_step(s.steps, s.k, s.time_ns, k, step_ns);
  const auto n = s.seat.size();
  for (auto* v : {&s.z_m, &s.z_dot_mps, &s.z_ddot_mps2, &s.x_ddot_mps2, &s.y_ddot_mps2})
    v->resize(v->size() + n, 0.0);
  return static_cast<std::size_t>(s.steps - 1);
}

std::size_t add_step(dds::body_response& s, common::step_index k, common::time_ns step_ns,
                     bool with_floor) {
  start_step(s.steps, s.k, s.time_ns, k, step_ns);
  const auto n = s.seat.size();
  s.acc_mps2.resize(s.acc_mps2.size() + n * s.point.size(), 0.0);
  s.seat_force_n.resize(s.seat_force_n.size() + n, 0.0);
  if (with_floor) s.floor_acc_mps2.resize(s.floor_acc_mps2.size() + 3 * n, 0.0);
  return static_cast<std::size_t>(s.steps - 1);
}

std::size_t add_step(dds::wheel_input& s, common::step_index k, common::time_ns step_ns,
                     std::size_t contacts) {
  start_step(s.steps, s.k, s.time_ns, k, step_ns);
  s.elevation_m.resize(s.elevation_m.size() + contacts, 0.0);
  s.elevation_rate_mps.resize(s.elevation_rate_mps.size() + contacts, 0.0);
  return static_cast<std::size_t>(s.steps - 1);
}

}  // namespace busride::component
