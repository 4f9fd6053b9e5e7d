#include "busride/farm/scenario_text.hpp"

#include <google/protobuf/text_format.h>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"

namespace busride::orchestration {

scenario from_config(const config::Scenario& c, const std::string& where) {
  scenario s;
  if (!c.id().empty()) s.id = c.id();
  if (!c.vehicle().empty()) s.vehicle = c.vehicle();
  s.seat_layout = c.seat_layout().empty() ? s.vehicle : c.seat_layout();
  if (!c.occupant().empty()) s.occupant = c.occupant();
  if (!c.has_road()) throw common::input_error(where, "field road is missing");
  s.road = c.road();
  s.speed_kmh = c.speed_kmh();
  s.seats.assign(c.seats().begin(), c.seats().end());
  if (c.step_ns() != 0) s.step_ns = c.step_ns();
  if (c.duration_ns() != 0) s.duration_ns = c.duration_ns();
  s.method =
      c.integrator() == config::CVODE ? linear::integrator::cvode : linear::integrator::exact;
  s.coupling_mode = c.coupling() == config::TWO_WAY ? coupling::two_way : coupling::one_way;
  try {
    validate(s);
  } catch (const common::input_error& e) {
    throw common::input_error(where, e.what());
  }
  return s;
}

std::string to_text(const scenario& s) {
  // Text format prints doubles with round-trip precision, so every process rebuilds the same
  // scenario.
  std::string text;
  google::protobuf::TextFormat::PrintToString(to_config(s), &text);
  return text;
}

scenario scenario_from_text(const std::string& text, const std::string& where) {
  config::Scenario c;
  common::parse_text_config(text, where, c);
  return from_config(c, where);
}

scenario load_scenario(const std::string& path) {
  config::Scenario c;
  common::load_config(path, c);
  return from_config(c, path);
}

}  // namespace busride::orchestration
