#include "busride/farm/scenario_text.hpp"

#include <google/protobuf/text_format.h>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"

namespace busride::orchestration {

config::Scenario to_config(const scenario& s) {
  config::Scenario c;
  c.set_id(s.id);
  c.set_vehicle(s.vehicle);
  c.set_seat_layout(s.seat_layout);
  c.set_occupant(s.occupant);
  *c.mutable_road() = s.road;
  c.set_speed_kmh(s.speed_kmh);
  for (const auto& seat : s.seats) c.add_seats(seat);
  c.set_duration_ns(s.duration_ns);
  c.set_step_ns(s.step_ns);
  c.set_integrator(s.method == linear::integrator::cvode ? config::CVODE : config::EXACT);
  c.set_coupling(s.coupling_mode == coupling::two_way ? config::TWO_WAY : config::ONE_WAY);
  return c;
}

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
