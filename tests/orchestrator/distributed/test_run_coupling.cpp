// Two-way coupling error: the chain with the explicit seat-force coupling (force of t_k held over
// [t_k, t_k+1], docs/time-and-lockstep.md) against the monolithic solution of the joined vehicle +
// occupant system. The distributed two-way run equals run_in_process two-way exactly
// (test_run_distributed), so this measures the coupling error of both.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "busride/linear/linear_system.hpp"
#include "busride/chain/chain.hpp"
#include "busride/road/road_stage.hpp"

namespace busride {
namespace {

// The joined system: vehicle DOFs, then every seat's occupant in absolute coordinates attached
// to its floor point. With r the floor-point rows of z and ż, the occupant sees
// u_o = [rᵀ q_v, rᵀ q̇_v]; the vehicle feels the occupant's seat-mount force
// f = c_f [q_o; q̇_o] + d_f u_o at the mount (column G_f of with_seat_forces).
struct monolithic {
  linear::second_order_system sys;
  std::vector<int> occupant_offset;  // first DOF of each seat's occupant
  int vehicle_dofs = 0;
};

monolithic join(const orchestration::chain_models& m) {
  // The occupants' mass leaves the body where they are coupled, as in the chain.
  const auto vs = m.vehicle.with_seat_forces(
      m.mounts, std::vector<double>(m.mounts.size(), m.occupant->translational_mass_kg()));
  const auto floor = m.vehicle.floor_motion_outputs(m.mounts, vs);
  const auto& os = m.occupant->absolute_system();
  const auto& oo = m.occupant->absolute_outputs();
  const int nv = vs.dofs(), no = os.dofs(), seats = static_cast<int>(m.mounts.size());
  const int road_inputs = vs.inputs() - seats;
  const int n = nv + seats * no;
  monolithic j;
  j.vehicle_dofs = nv;
  auto& s = j.sys;
  s.mass = Eigen::MatrixXd::Zero(n, n);
  s.damping = Eigen::MatrixXd::Zero(n, n);
  s.stiffness = Eigen::MatrixXd::Zero(n, n);
  s.input = Eigen::MatrixXd::Zero(n, road_inputs);
  s.mass.topLeftCorner(nv, nv) = vs.mass;
  s.damping.topLeftCorner(nv, nv) = vs.damping;
  s.stiffness.topLeftCorner(nv, nv) = vs.stiffness;
  s.input.topRows(nv) = vs.input.leftCols(road_inputs);
  const Eigen::RowVectorXd cf = oo.c.row(oo.c.rows() - 1), df = oo.d.row(oo.d.rows() - 1);
  for (int i = 0; i < seats; ++i) {
    const int o = nv + i * no;
    j.occupant_offset.push_back(o);
    const Eigen::RowVectorXd r = floor.c.row(3 * i).head(nv);       // z = r q_v
    const Eigen::RowVectorXd rd = floor.c.row(3 * i + 1).tail(nv);  // ż = rd q̇_v
    const Eigen::VectorXd gf = vs.input.col(road_inputs + i);
    s.mass.block(o, o, no, no) = os.mass;
    s.damping.block(o, o, no, no) = os.damping;
    s.stiffness.block(o, o, no, no) = os.stiffness;
    s.stiffness.block(o, 0, no, nv) = -os.input.col(0) * r;
    s.damping.block(o, 0, no, nv) = -os.input.col(1) * rd;
    // Vehicle rows: M q̈ + C q̇ + K q = G_r u + gf·f, f moved to the left-hand side.
    s.stiffness.block(0, o, nv, no) -= gf * cf.head(no);
    s.damping.block(0, o, nv, no) -= gf * cf.tail(no);
    s.stiffness.topLeftCorner(nv, nv) -= gf * (df(0) * r);
    s.damping.topLeftCorner(nv, nv) -= gf * (df(1) * rd);
  }
  return j;
}

TEST(TwoWayCoupling, ErrorAgainstTheMonolithicSystemIsBelowOnePercentAtOneMillisecond) {
  common::scenario s;
  s.road.mutable_pulse_bump()->set_height_m(0.06);
  s.road.mutable_pulse_bump()->set_length_m(0.2);
  s.road.mutable_pulse_bump()->set_lead_in_m(2.0);
  s.speed_kmh = 40;
  s.duration_ns = 2 * common::ns_per_second;
  s.coupling_mode = common::coupling::two_way;
  const auto models = orchestration::load_chain_models(s);
  const auto chain = orchestration::run_in_process(s);
  auto one_way_s = s;
  one_way_s.coupling_mode = common::coupling::one_way;
  const auto one_way = orchestration::run_in_process(one_way_s);

  const auto j = join(models);
  const auto stepper = linear::make_exact_stepper(linear::to_state_space(j.sys), s.step_ns);
  const auto ss = linear::to_state_space(j.sys);
  stepper->reset(Eigen::VectorXd::Zero(2 * j.sys.dofs()));
  road::road_stage road(s, road::contacts_of(models.vehicle.contacts()));
  const auto& oo = models.occupant->absolute_outputs();
  const int seat_point = occupant::point_index(*models.occupant, "seat");
  const int nv = j.vehicle_dofs, no = models.occupant->absolute_system().dofs(), n = j.sys.dofs();
  const auto floor_rows = models.vehicle.floor_motion_outputs(
      models.mounts,
      models.vehicle.with_seat_forces(
          models.mounts,
          std::vector<double>(models.mounts.size(), models.occupant->translational_mass_kg())));

  for (std::size_t seat = 0; seat < s.seats.size(); ++seat) {
    const auto ref = chain.column(s.seats[seat] + ".seat.acc_z");
    const auto ow = one_way.column(s.seats[seat] + ".seat.acc_z");
    stepper->reset(Eigen::VectorXd::Zero(2 * n));
    Eigen::VectorXd u0, u1;
    double err2 = 0, ref2 = 0, ow2 = 0;
    for (common::step_index k = 0; k < s.steps(); ++k) {
      road.sample(k, u0);
      road.sample(k + 1, u1);
      stepper->advance(u0, u1);
      const Eigen::VectorXd& x = stepper->state();
      const int o = j.occupant_offset[seat];
      Eigen::VectorXd xo(2 * no);
      xo << x.segment(o, no), x.segment(n + o, no);
      Eigen::VectorXd uo(2);
      uo << floor_rows.c.row(3 * static_cast<int>(seat)).head(nv).dot(x.head(nv)),
          floor_rows.c.row(3 * static_cast<int>(seat) + 1).tail(nv).dot(x.segment(n, nv));
      const double mono = oo.c.row(seat_point).dot(xo) + oo.d.row(seat_point).dot(uo);
      const auto row = static_cast<std::size_t>(k + 1);
      err2 += (ref[row] - mono) * (ref[row] - mono);
      ow2 += (ow[row] - mono) * (ow[row] - mono);
      ref2 += mono * mono;
    }
    const double rel = std::sqrt(err2 / ref2), rel_one_way = std::sqrt(ow2 / ref2);
    std::cout << "[ coupling ] " << s.seats[seat] << ": two-way explicit coupling error "
              << 100 * rel << " % of the seat-point r.m.s. (one-way: " << 100 * rel_one_way
              << " %), h = 1 ms\n";
    RecordProperty(s.seats[seat] + "_coupling_error_percent", std::to_string(100 * rel));
    EXPECT_LT(rel, 0.01);
    EXPECT_LT(rel, rel_one_way);  // the coupling does something the one-way chain lacks
  }
  (void)ss;
}

}  // namespace
}  // namespace busride
