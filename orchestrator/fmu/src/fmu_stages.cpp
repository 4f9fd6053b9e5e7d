#include "busride/fmu/fmu_stages.hpp"

#include <cmath>
#include <stdexcept>

#include "busride/common/error.hpp"

namespace busride::fmu {
namespace st = ::busride::stage;

namespace {

linear::second_order_system system_of(const model_data& d, const std::string& prefix) {
  linear::second_order_system s;
  s.mass = d.matrix(prefix + ".M");
  s.damping = d.matrix(prefix + ".C");
  s.stiffness = d.matrix(prefix + ".K");
  s.input = d.matrix(prefix + ".G");
  return s;
}

linear::output_map outputs_of(const model_data& d, const std::string& prefix) {
  linear::output_map o;
  o.c = d.matrix(prefix + ".out.C");
  o.d = d.matrix(prefix + ".out.D");
  return o;
}

common::time_ns step_of(const model_data& d) {
  return static_cast<common::time_ns>(d.number("step_ns"));
}

void assign(Eigen::VectorXd& into, std::span<const double> values) {
  into = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

void require_finite(const Eigen::VectorXd& u, const char* what) {
  if (!u.allFinite()) throw common::input_error(what, "a non-finite input");
}

}  // namespace

void state_reader::need(std::size_t n) const {
  if (bytes.size() - at < n) throw std::invalid_argument("the FMU state is truncated");
}

namespace {
void put_vector(state_writer& out, const Eigen::VectorXd& x) {
  out.put_all(std::span<const double>(x.data(), static_cast<std::size_t>(x.size())));
}
Eigen::VectorXd get_vector(state_reader& in, Eigen::Index size) {
  Eigen::VectorXd x(size);
  in.get_all(std::span<double>(x.data(), static_cast<std::size_t>(size)));
  return x;
}
}  // namespace

linear_block::linear_block(const linear::second_order_system& sys, linear::output_map out,
                           linear::integrator method, common::time_ns step)
    : ss_(linear::to_state_space(sys)), out_(std::move(out)), method_(method), step_(step) {
  if (out_.c.cols() != ss_.a.rows() || out_.d.cols() != ss_.b.cols() ||
      out_.c.rows() != out_.d.rows())
    throw std::runtime_error("the FMU's model data: the read-out does not fit the system");
  auto s = linear::make_stepper(method_, ss_, step_);
  current_ = s.get();
  steppers_.emplace(step_, std::move(s));
  reset(Eigen::VectorXd::Zero(ss_.a.rows()));
}

void linear_block::reset(const Eigen::VectorXd& x0) {
  current_ = steppers_.at(step_).get();
  current_->reset(x0);
}

void linear_block::advance(common::time_ns h, const Eigen::VectorXd& u_begin,
                           const Eigen::VectorXd& u_end) {
  auto it = steppers_.find(h);
  if (it == steppers_.end()) {
    // Keep the scenario's step and a few others: a master that changes h every step does not
    // fill memory with discretisations.
    if (steppers_.size() >= 8)
      for (auto e = steppers_.begin(); e != steppers_.end(); ++e)
        if (e->first != step_ && e->second.get() != current_) {
          steppers_.erase(e);
          break;
        }
    it = steppers_.emplace(h, linear::make_stepper(method_, ss_, h)).first;
  }
  if (it->second.get() != current_) {
    it->second->reset(current_->state());
    current_ = it->second.get();
  }
  current_->advance(u_begin, u_end);
}

table_road_stage::table_road_stage(const model_data& d)
    : table_(d.matrix("road.table")), step_(step_of(d)) {
  outputs_.push_back({std::string(st::topic::wheel_input),
                      false,
                      {},
                      st::wheel_input_signals(d.names("contacts"))});
  if (table_.cols() != static_cast<Eigen::Index>(outputs_[0].signals.size()) || table_.rows() < 1)
    throw std::runtime_error("the FMU's model data: road.table does not fit its contacts");
  now_.assign(static_cast<std::size_t>(table_.cols()), 0.0);
}

void table_road_stage::sample_at(common::time_ns t) {
  const auto last = static_cast<common::time_ns>(table_.rows() - 1);
  if (t < 0 || t > last * step_)
    throw std::out_of_range("t = " + std::to_string(common::to_seconds(t)) +
                            " s is outside the road baked into this FMU (0 to " +
                            std::to_string(common::to_seconds(last * step_)) +
                            " s): export it with a longer --duration-s");
  const auto k = t / step_;
  const auto r = t % step_;
  for (Eigen::Index j = 0; j < table_.cols(); ++j) {
    const double a = table_(k, j);
    // On the grid the table's own value (what road_stage gives); between, a straight line.
    now_[static_cast<std::size_t>(j)] =
        r == 0 ? a
               : a + (table_(k + 1, j) - a) * (static_cast<double>(r) / static_cast<double>(step_));
  }
}

void table_road_stage::initialize(common::time_ns t0, std::span<const st::input_values>) {
  sample_at(t0);
}

void table_road_stage::do_step(common::time_ns t, common::time_ns h,
                               std::span<const st::input_values>) {
  sample_at(t + h);
}

void table_road_stage::save(state_writer& out) const {
  out.put_all(std::span<const double>(now_));
}
void table_road_stage::restore(state_reader& in) {
  in.get_all(std::span<double>(now_));
}

linear_vehicle_stage::linear_vehicle_stage(const model_data& d)
    : block_(system_of(d, "vehicle"), outputs_of(d, "vehicle"),
             linear::parse_integrator(d.name("method")), step_of(d)),
      mounts_(d.names("seats").size()),
      two_way_(d.number("two_way") != 0) {
  const auto& seats = d.names("seats");
  std::vector<std::string> dofs;
  for (const auto& n : d.names("vehicle.dofs")) dofs.push_back(n);
  for (const auto& n : d.names("vehicle.dofs")) dofs.push_back(n + ".rate");
  inputs_.push_back({std::string(st::topic::wheel_input),
                     false,
                     {},
                     st::wheel_input_signals(d.names("contacts")),
                     st::hold::first_order});
  if (two_way_)
    inputs_.push_back(
        {std::string(st::topic::seat_force), true, seats, {"force_z"}, st::hold::zero_order});
  outputs_.push_back(
      {std::string(st::topic::floor_motion), true, seats, st::floor_motion_signals()});
  outputs_.push_back({std::string(st::topic::vehicle_state), false, {}, dofs});
  const auto expected = inputs_[0].size() + (two_way_ ? mounts_ : 0);
  if (static_cast<std::size_t>(block_.inputs()) != expected)
    throw std::runtime_error("the FMU's model data: the vehicle has " +
                             std::to_string(block_.inputs()) + " inputs, its ports " +
                             std::to_string(expected));
  floor_.assign(mounts_ * st::floor_motion_signals().size(), 0.0);
  f_k_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mounts_));
}

Eigen::VectorXd linear_vehicle_stage::input(const Eigen::VectorXd& wheel,
                                            const Eigen::VectorXd& forces) const {
  if (!two_way_) return wheel;
  Eigen::VectorXd u(wheel.size() + forces.size());
  u << wheel, forces;
  return u;
}

// vehicle_stage::publish with floor_of: z, ż, z̈ per mount, then ẍ, ÿ per mount.
void linear_vehicle_stage::publish(const Eigen::VectorXd& y) {
  const auto n = static_cast<Eigen::Index>(mounts_);
  for (Eigen::Index i = 0; i < n; ++i) {
    double* at = floor_.data() + 5 * i;
    at[0] = y(3 * i);
    at[1] = y(3 * i + 1);
    at[2] = y(3 * i + 2);
    at[3] = y(3 * n + 2 * i);
    at[4] = y(3 * n + 2 * i + 1);
  }
}

void linear_vehicle_stage::initialize(common::time_ns, std::span<const st::input_values> in) {
  assign(u_k_, in[0].begin);
  require_finite(u_k_, "vehicle FMU road input");
  block_.reset(Eigen::VectorXd::Zero(block_.state().size()));
  // The seat forces at t0: none in a chain (the occupants step after the vehicle), the inputs
  // set in an FMU.
  Eigen::VectorXd f0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mounts_));
  if (two_way_ && in.size() > 1 && in[1].begin.size() == mounts_) {
    assign(f0, in[1].begin);
    require_finite(f0, "vehicle FMU seat force input");
  }
  publish(block_.respond(input(u_k_, f0)));
}

void linear_vehicle_stage::do_step(common::time_ns, common::time_ns h,
                                   std::span<const st::input_values> in) {
  assign(u_k_, in[0].begin);
  assign(u_k1_, in[0].end);
  if (two_way_) assign(f_k_, in[1].begin);
  require_finite(u_k_, "vehicle FMU road input");
  require_finite(u_k1_, "vehicle FMU road input");
  require_finite(f_k_, "vehicle FMU seat force input");
  // Explicit coupling: the seat force of t_k is held over the step (vehicle_simulator::advance).
  const Eigen::VectorXd end = input(u_k1_, f_k_);
  block_.advance(h, input(u_k_, f_k_), end);
  publish(block_.respond(end));
}

void linear_vehicle_stage::respond(std::span<const double> wheel, std::span<const double> forces) {
  assign(u_k1_, wheel);
  if (two_way_) assign(f_k_, forces);
  publish(block_.respond(input(u_k1_, f_k_)));
}

std::span<const double> linear_vehicle_stage::output(std::size_t port) const {
  if (port == 0) return floor_;
  const auto& x = block_.state();
  return {x.data(), static_cast<std::size_t>(x.size())};
}

// The state x and the published floor (restored into the scenario step's discretisation: both
// steppers take the state as it is, CVODE re-initialised every step).
void linear_vehicle_stage::save(state_writer& out) const {
  put_vector(out, block_.state());
  out.put_all(std::span<const double>(floor_));
}
void linear_vehicle_stage::restore(state_reader& in) {
  block_.reset(get_vector(in, block_.state().size()));
  in.get_all(std::span<double>(floor_));
}

linear_occupant_stage::linear_occupant_stage(const model_data& d,
                                             const std::vector<std::string>& seats)
    : points_(d.names("points").size()) {
  const auto method = linear::parse_integrator(d.name("method"));
  for (std::size_t i = 0; i < seats.size(); ++i)
    seats_.emplace_back(system_of(d, "occupant"), outputs_of(d, "occupant"), method, step_of(d));
  if (!seats_.empty() &&
      (seats_[0].inputs() != 1 ||
       static_cast<std::size_t>(d.matrix("occupant.out.C").rows()) != points_ + 1))
    throw std::runtime_error("the FMU's model data: the occupant does not fit its points");
  inputs_.push_back({std::string(st::topic::floor_motion),
                     true,
                     seats,
                     {"z", "vel_z", "acc_z"},
                     st::hold::first_order});
  outputs_.push_back({std::string(st::topic::body_response), true, seats, d.names("points")});
  outputs_.push_back({std::string(st::topic::seat_force), true, seats, {"force_z"}});
  body_.assign(seats.size() * points_, 0.0);
  force_.assign(seats.size(), 0.0);
}

namespace {
Eigen::VectorXd acceleration(std::span<const double> floor, std::size_t seat) {
  const double a = floor[3 * seat + 2];
  if (!std::isfinite(a))
    throw common::input_error("floor_motion.z_ddot_mps2", "non-finite floor input");
  return Eigen::VectorXd::Constant(1, a);
}
}  // namespace

void linear_occupant_stage::publish(std::size_t seat, const Eigen::VectorXd& y) {
  for (std::size_t j = 0; j < points_; ++j)
    body_[seat * points_ + j] = y(static_cast<Eigen::Index>(j));
  force_[seat] = y(y.size() - 1);
}

void linear_occupant_stage::initialize(common::time_ns, std::span<const st::input_values> in) {
  for (std::size_t i = 0; i < seats_.size(); ++i) {
    const Eigen::VectorXd u = acceleration(in[0].begin, i);
    seats_[i].reset(Eigen::VectorXd::Zero(seats_[i].state().size()));
    publish(i, seats_[i].respond(u));
  }
}

void linear_occupant_stage::do_step(common::time_ns, common::time_ns h,
                                    std::span<const st::input_values> in) {
  for (std::size_t i = 0; i < seats_.size(); ++i) {
    const Eigen::VectorXd u_end = acceleration(in[0].end, i);
    seats_[i].advance(h, acceleration(in[0].begin, i), u_end);
    publish(i, seats_[i].respond(u_end));
  }
}

void linear_occupant_stage::respond(std::span<const double> floor) {
  for (std::size_t i = 0; i < seats_.size(); ++i)
    publish(i, seats_[i].respond(acceleration(floor, i)));
}

void linear_occupant_stage::save(state_writer& out) const {
  for (const auto& seat : seats_) put_vector(out, seat.state());
  out.put_all(std::span<const double>(body_));
  out.put_all(std::span<const double>(force_));
}
void linear_occupant_stage::restore(state_reader& in) {
  for (auto& seat : seats_) seat.reset(get_vector(in, seat.state().size()));
  in.get_all(std::span<double>(body_));
  in.get_all(std::span<double>(force_));
}

running_rating_stage::running_rating_stage(const std::vector<std::string>& seats,
                                           const std::vector<std::string>& points,
                                           common::time_ns step)
    : seats_(seats.size()),
      points_(points.size()),
      step_(step),
      fs_hz_(1e9 / static_cast<double>(step)) {
  inputs_.push_back({std::string(st::topic::body_response), true, seats, points, st::hold::sample});
  std::vector<std::string> signals;
  for (const auto& p : points) {
    signals.push_back(p + ".a_w");
    signals.push_back(p + ".vdv");
  }
  outputs_.push_back({"rating", true, seats, signals});
  figures_.assign(seats_ * points_ * 2, 0.0);
}

void running_rating_stage::record(std::span<const double> body) {
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    channels_[i].add(body[i]);
    const auto m = channels_[i].result();
    figures_[2 * i] = m.a_w;
    figures_[2 * i + 1] = m.vdv;
  }
}

void running_rating_stage::initialize(common::time_ns, std::span<const st::input_values> in) {
  channels_.clear();
  for (std::size_t i = 0; i < seats_ * points_; ++i)
    channels_.emplace_back(fs_hz_, evaluator::weighting::wk);
  record(in[0].end);
}

void running_rating_stage::do_step(common::time_ns t, common::time_ns h,
                                   std::span<const st::input_values> in) {
  if ((t + h) % step_ == 0) record(in[0].end);
}

}  // namespace busride::fmu

namespace busride::fmu {

void running_rating_stage::save(state_writer& out) const {
  out.put(static_cast<std::uint64_t>(channels_.size()));
  for (const auto& c : channels_) {
    const auto s = c.save();
    out.put_all(std::span<const long double>(s));
  }
  out.put_all(std::span<const double>(figures_));
}

void running_rating_stage::restore(state_reader& in) {
  if (in.get<std::uint64_t>() != seats_ * points_)
    throw std::invalid_argument("the FMU state holds another rating");
  channels_.clear();
  for (std::size_t i = 0; i < seats_ * points_; ++i) {
    channels_.emplace_back(fs_hz_, evaluator::weighting::wk);
    const auto size = channels_.back().save().size();
    channels_.back().restore(in.get_vector<long double>(size));
  }
  in.get_all(std::span<double>(figures_));
}

}  // namespace busride::fmu
