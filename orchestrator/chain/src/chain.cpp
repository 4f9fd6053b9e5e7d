#include "busride/chain/chain.hpp"

#include "busride/evaluator/evaluator_stage.hpp"
#include "busride/occupant/occupant_stage.hpp"
#include "busride/road/road_stage.hpp"
#include "busride/stage/stage_chain.hpp"
#include "busride/vehicle/vehicle_stage.hpp"

namespace busride::orchestration {

chain_models load_chain_models(const scenario& s) {
  chain_models m{vehicle::vehicle_model::load(s.vehicle), {}, nullptr};
  m.mounts = vehicle::scenario_mounts(s, m.vehicle);
  m.occupant = occupant::load_occupant_model(s.occupant);
  return m;
}

double coupled_mass_kg(const scenario& s, const chain_models& m) {
  return vehicle::removes_coupled_mass(s, m.vehicle) ? m.occupant->translational_mass_kg() : 0.0;
}

std::vector<std::string> signal_names(const scenario& s, const std::vector<std::string>& points) {
  std::vector<std::string> names;
  for (const auto& seat : s.seats) {
    // z, vel_z, acc_z, then acc_x (fore-aft) and acc_y (lateral) as a floor-fixed accelerometer
    // reads them: the stages' floor_motion layout.
    for (const auto& f : stage::floor_motion_signals()) names.push_back(seat + ".floor." + f);
    for (const auto& p : points) names.push_back(seat + "." + p + ".acc_z");
    names.push_back(seat + ".seat.force_z");
  }
  return names;
}

void fill_row(std::vector<double>& row, const std::vector<vehicle::mount_motion>& floors,
              const std::vector<occupant::body_response>& bodies) {
  row.clear();
  for (std::size_t i = 0; i < floors.size(); ++i) {
    row.push_back(floors[i].z_m);
    row.push_back(floors[i].z_dot_mps);
    row.push_back(floors[i].z_ddot_mps2);
    row.push_back(floors[i].x_ddot_mps2);
    row.push_back(floors[i].y_ddot_mps2);
    for (double a : bodies[i].acc_mps2) row.push_back(a);
    row.push_back(bodies[i].seat_force_n);
  }
}

void run_in_process(const scenario& s, timeseries_sink& out) {
  run_in_process(s, out, chain_options{});
}

void run_in_process(const scenario& s, timeseries_sink& out, bool states) {
  run_in_process(s, out, chain_options{states, false});
}

std::vector<evaluator::metric_row> run_in_process(const scenario& s, timeseries_sink& out,
                                                  const chain_options& options) {
  const auto models = load_chain_models(s);
  // The stages in step order, as the distributed run steps them: road, vehicle, occupants, and
  // the rating of every seat's body points and floor.
  std::vector<std::unique_ptr<stage::stage>> stages;
  stages.push_back(
      std::make_unique<road::road_stage>(s, road::contacts_of(models.vehicle.contacts())));
  stages.push_back(std::make_unique<vehicle::vehicle_stage>(s, models.vehicle, models.mounts,
                                                            coupled_mass_kg(s, models)));
  auto occupants = std::make_unique<occupant::occupant_stage>(s, *models.occupant);
  const auto points = occupants->point_names();
  stages.push_back(std::move(occupants));
  const auto travel = models.occupant->seat_travel();
  if (options.rate)
    stages.push_back(std::make_unique<evaluator::evaluator_stage>(
        s.seats, points, 1e9 / static_cast<double>(s.step_ns), s.seats, std::vector<std::string>{},
        travel ? travel->limit_m : 0.0, evaluator::body_weighting_of(s)));
  stage::stage_chain chain(std::move(stages));
  auto& vehicle = chain.at(1);
  auto& body = chain.at(2);
  const auto floor_port = stage::output_port(vehicle, stage::topic::floor_motion);
  const auto state_port = stage::output_port(vehicle, stage::topic::vehicle_state);
  const auto body_port = stage::output_port(body, stage::topic::body_response);
  const auto force_port = stage::output_port(body, stage::topic::seat_force);
  const auto seats = s.seats.size();
  const auto n_floor = stage::floor_motion_signals().size();
  const auto n_points = points.size();

  auto names = signal_names(s, points);
  if (options.states)
    names.insert(names.end(), vehicle.outputs()[state_port].signals.begin(),
                 vehicle.outputs()[state_port].signals.end());
  out.begin(names);
  std::vector<double> row;
  // One row of the series: per seat its floor, its body points and its seat force, then (with
  // states) the vehicle's x = [q; q̇].
  auto write_row = [&](common::time_ns t) {
    row.clear();
    const auto floor = vehicle.output(floor_port);
    const auto acc = body.output(body_port);
    const auto force = body.output(force_port);
    for (std::size_t i = 0; i < seats; ++i) {
      row.insert(row.end(), floor.begin() + static_cast<std::ptrdiff_t>(i * n_floor),
                 floor.begin() + static_cast<std::ptrdiff_t>((i + 1) * n_floor));
      row.insert(row.end(), acc.begin() + static_cast<std::ptrdiff_t>(i * n_points),
                 acc.begin() + static_cast<std::ptrdiff_t>((i + 1) * n_points));
      row.push_back(force[i]);
    }
    if (options.states) {
      const auto x = vehicle.output(state_port);
      row.insert(row.end(), x.begin(), x.end());
    }
    out.row(t, row);
  };

  chain.initialize(0);
  write_row(0);
  for (common::step_index k = 0; k < s.steps(); ++k) {
    chain.do_step(common::step_time(k, s.step_ns), s.step_ns);
    write_row(common::step_time(k + 1, s.step_ns));
  }
  out.end();
  return chain.finish();
}

timeseries run_in_process(const scenario& s) {
  timeseries_collector out;
  run_in_process(s, out);
  return std::move(out.series());
}

}  // namespace busride::orchestration
