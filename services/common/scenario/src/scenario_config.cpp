#include "busride/scenario/scenario_config.hpp"

namespace busride::common {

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
  if (s.body_weighting != "wk") c.set_body_weighting(s.body_weighting);
  return c;
}

scenario scenario_fields(const config::Scenario& c) {
  scenario s;
  s.id = c.id();
  s.vehicle = c.vehicle();
  s.seat_layout = c.seat_layout();
  s.occupant = c.occupant();
  s.road = c.road();
  s.speed_kmh = c.speed_kmh();
  s.seats.assign(c.seats().begin(), c.seats().end());
  s.duration_ns = c.duration_ns();
  s.step_ns = c.step_ns();
  s.method =
      c.integrator() == config::CVODE ? linear::integrator::cvode : linear::integrator::exact;
  s.coupling_mode = c.coupling() == config::TWO_WAY ? coupling::two_way : coupling::one_way;
  if (!c.body_weighting().empty()) s.body_weighting = c.body_weighting();
  return s;
}

}  // namespace busride::common
