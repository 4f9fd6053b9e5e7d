#pragma once
// The in-process chain runner: road → vehicle → occupants stepped in one process through the
// same stage objects (services/<name>/stage) the DDS component processes call, so both paths
// execute identical arithmetic and agree bit for bit (one-way).
#include <memory>
#include <string>
#include <vector>

#include "busride/scenario/scenario.hpp"
#include "busride/evaluator/evaluator_stage.hpp"
#include "busride/occupant/occupant_model.hpp"
#include "busride/occupant/occupant_simulator.hpp"
#include "busride/chain/timeseries.hpp"
#include "busride/vehicle/vehicle_model.hpp"
#include "busride/vehicle/vehicle_stage.hpp"

namespace busride::orchestration {

using common::coupling;
using common::scenario;

// Everything the chain derives from a scenario: built the same way in every process.
struct chain_models {
  vehicle::vehicle_model vehicle;
  std::vector<vehicle::seat_mount> mounts;  // the scenario's seats, in scenario order
  std::shared_ptr<const occupant::occupant_model> occupant;
};
// Throws common::input_error naming the scenario field for an unknown preset, seat or model.
chain_models load_chain_models(const scenario& s);
// The mass the vehicle stage removes per coupled seat: the occupant's translational mass when
// the vehicle removes the coupled mass (vehicle::removes_coupled_mass), else 0.
double coupled_mass_kg(const scenario& s, const chain_models& m);

// Column names of a run: per seat floor.{z,vel_z,acc_z,acc_x,acc_y}, then every body point's acc_z,
// then seat.force_z (the force of the seat on the floor, N, positive up).
std::vector<std::string> signal_names(const scenario& s, const std::vector<std::string>& points);

// One row (time t_k) of every seat's floor motion and body response, in signal_names() order.
void fill_row(std::vector<double>& row, const std::vector<vehicle::mount_motion>& floors,
              const std::vector<occupant::body_response>& bodies);

// What run_in_process does beside the series: the vehicle's states after the seats' columns
// (`<body>.<dof>`, m or rad, deviation from static equilibrium, and `<body>.<dof>.rate`, in the
// vehicle's DOF order), and the rating of every seat's body points and floor by the evaluator
// stage (the metrics of `busride run`, in the same order).
struct chain_options {
  bool states = false;
  bool rate = false;
};
// The chain through the stage interface (stage::stage_chain): rows go to `out` as they are
// computed (memory does not grow with the duration); returns the metrics when options.rate.
std::vector<evaluator::metric_row> run_in_process(const scenario& s, timeseries_sink& out,
                                                  const chain_options& options);

// The whole chain in this process: the reference for the distributed run. Rows go to `out` as
// they are computed (memory does not grow with the duration); end() after the last step.
void run_in_process(const scenario& s, timeseries_sink& out);
// The same, with the vehicle's generalized coordinates and velocities after the seats' columns
// when `states`: `<body>.<dof>` (m or rad, deviation from static equilibrium) and
// `<body>.<dof>.rate` (m/s or rad/s), in the vehicle's DOF order.
void run_in_process(const scenario& s, timeseries_sink& out, bool states);
// The same, collected in memory (short runs, tests).
timeseries run_in_process(const scenario& s);

}  // namespace busride::orchestration
