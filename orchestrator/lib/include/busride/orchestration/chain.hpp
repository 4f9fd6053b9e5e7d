#pragma once
// The simulation chain road → vehicle → occupants as three stages with a do-step interface.
// The same stage objects run in one process (run_in_process) and inside the DDS component
// processes, so both paths execute identical arithmetic and agree bit for bit (one-way).
#include <Eigen/Dense>

#include <memory>
#include <string>
#include <vector>

#include "busride/occupant/occupant_model.hpp"
#include "busride/occupant/occupant_simulator.hpp"
#include "busride/orchestration/scenario.hpp"
#include "busride/orchestration/timeseries.hpp"
#include "busride/road/road.hpp"
#include "busride/vehicle/vehicle_model.hpp"
#include "busride/vehicle/vehicle_simulator.hpp"

namespace busride::orchestration {

// Everything a component derives from a scenario: built the same way in every process.
struct chain_models {
  vehicle::vehicle_model vehicle;
  std::vector<vehicle::seat_mount> mounts;  // the scenario's seats, in scenario order
  std::shared_ptr<const occupant::occupant_model> occupant;
};
chain_models load_chain_models(const scenario& s);

// Road: elevation and elevation rate at every tyre contact at t_k (no inputs).
class road_stage {
 public:
  road_stage(const scenario& s, const vehicle::vehicle_model& vehicle);
  // Fills [elevation per contact..., rate per contact...] at step k.
  void sample(common::step_index k, Eigen::VectorXd& wheel_input) const;
  int size() const { return 2 * static_cast<int>(contacts_); }

 private:
  std::unique_ptr<road::wheel_input_sampler> sampler_;
  std::size_t contacts_ = 0;
  common::time_ns step_ns_;
};

// Vehicle: advances with the road input as a first-order hold and (two-way) the seat forces of
// t_k held over the interval; outputs z, ż, z̈ of the floor at every mount.
class vehicle_stage {
 public:
  vehicle_stage(const scenario& s, const chain_models& models);
  Eigen::VectorXd initial(const Eigen::VectorXd& wheel_input_0);
  Eigen::VectorXd advance(const Eigen::VectorXd& wheel_input_k,
                          const Eigen::VectorXd& wheel_input_k1,
                          const Eigen::VectorXd& seat_forces_k);
  int seats() const { return static_cast<int>(mounts_); }

 private:
  Eigen::VectorXd input(const Eigen::VectorXd& wheel_input, const Eigen::VectorXd& forces) const;
  vehicle::vehicle_simulator simulator_;
  std::size_t mounts_;
  bool two_way_;
};

// One occupant per seat, driven by that seat's floor motion.
class occupant_stage {
 public:
  occupant_stage(const scenario& s, const chain_models& models,
                 occupant::input_mode mode = occupant::input_mode::floor_acceleration);
  occupant::body_response initial(int seat, const occupant::floor_motion& floor);
  occupant::body_response advance(int seat, const occupant::floor_motion& begin,
                                  const occupant::floor_motion& end);
  const std::vector<std::string>& point_names() const;
  int seats() const { return static_cast<int>(simulators_.size()); }

 private:
  std::vector<occupant::occupant_simulator> simulators_;
};

// Floor motion of seat i from the vehicle stage's output vector (z, ż, z̈ per mount).
occupant::floor_motion floor_of(const Eigen::VectorXd& vehicle_outputs, int seat);

// Column names of a run: per seat floor.{z,vel_z,acc_z}, then every body point's acc_z, then
// seat.force_z (the force of the seat on the floor, N, positive up).
std::vector<std::string> signal_names(const scenario& s, const std::vector<std::string>& points);

// Appends one row (time t_k) of every seat's floor motion and body response.
void append_row(timeseries& out, common::time_ns t,
                const std::vector<occupant::floor_motion>& floors,
                const std::vector<occupant::body_response>& bodies);

// The whole chain in this process: the reference for the distributed run.
timeseries run_in_process(const scenario& s);

}  // namespace busride::orchestration
