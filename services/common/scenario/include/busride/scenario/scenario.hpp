#pragma once
// One scenario of a study: which coach, road, speed, seats and occupant model, and how to run it.
#include <string>
#include <vector>

#include "busride/common/time.hpp"
#include "busride/linear/linear_system.hpp"
#include "road.pb.h"

namespace busride::common {

enum class coupling { one_way, two_way };
coupling parse_coupling(const std::string& name);  // "one-way" | "two-way"
std::string to_string(coupling c);

struct scenario {
  std::string id = "default";
  std::string vehicle = "county29";      // preset name or path
  std::string seat_layout = "county29";  // preset name or path
  std::string occupant = "source-4dof";  // occupant model name or path
  config::Road road;
  double speed_kmh = 40.0;
  std::vector<std::string> seats{"front_passenger", "row3"};
  time_ns duration_ns = 5 * ns_per_second;
  time_ns step_ns = 1'000'000;  // 1 ms
  linear::integrator method = linear::integrator::exact;
  coupling coupling_mode = coupling::one_way;
  // The body points' vertical weighting: "wk" (ISO 2631-1) or "wb" (BS 6841:1987).
  std::string body_weighting = "wk";

  step_index steps() const { return steps_in(duration_ns, step_ns); }
  double speed_mps() const { return speed_kmh / 3.6; }
};

// The longest run a scenario may ask for: a week of daily exposures. Runs stream their output,
// so memory does not limit this; a typo such as 1e9 s (31 years) is caught here instead.
inline constexpr time_ns max_duration_ns = 7 * 24 * 3600 * ns_per_second;

// Throws input_error naming the field when a value is out of range.
void validate(const scenario& s);

}  // namespace busride::common
