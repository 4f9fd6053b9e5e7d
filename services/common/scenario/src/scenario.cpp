#include "busride/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>

#include "busride/common/error.hpp"

namespace busride::common {

coupling parse_coupling(const std::string& name) {
  if (name == "one-way") return coupling::one_way;
  if (name == "two-way") return coupling::two_way;
  throw input_error("--coupling", "unknown coupling '" + name + "' (one-way | two-way)");
}

std::string to_string(coupling c) {
  return c == coupling::one_way ? "one-way" : "two-way";
}

void validate(const scenario& s) {
  const std::string where = "scenario '" + s.id + "'";
  if (!std::isfinite(s.speed_kmh) || s.speed_kmh <= 0.0)
    throw input_error(where, "field speed_kmh must be a positive finite speed, got " +
                                 std::to_string(s.speed_kmh));
  if (s.speed_kmh > 200.0)
    throw input_error(where, "field speed_kmh " + std::to_string(s.speed_kmh) +
                                 " is beyond any coach (max 200 km/h)");
  if (s.step_ns <= 0) throw input_error(where, "field step must be positive");
  if (s.body_weighting != "wk" && s.body_weighting != "wb")
    throw input_error(where, "field body_weighting must be wk (ISO 2631-1) or wb (BS 6841), got '" +
                                 s.body_weighting + "'");
  if (s.duration_ns < s.step_ns)
    throw input_error(where, "field duration is shorter than one step");
  if (s.duration_ns > max_duration_ns)
    throw input_error(where, "field duration " + std::to_string(to_seconds(s.duration_ns)) +
                                 " s is longer than the longest run (7 days = " +
                                 std::to_string(max_duration_ns / ns_per_second) + " s)");
  if (s.seats.empty()) throw input_error(where, "field seats is empty");
  // A seat twice would write its columns twice and rate it twice.
  for (auto it = s.seats.begin(); it != s.seats.end(); ++it)
    if (std::find(s.seats.begin(), it, *it) != it)
      throw input_error(where, "field seats lists seat '" + *it + "' twice");
}

}  // namespace busride::common
