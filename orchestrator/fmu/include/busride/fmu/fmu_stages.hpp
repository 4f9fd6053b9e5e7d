#pragma once
// The stages an exported FMU runs, built from its resolved model data (model_data.hpp) instead of
// the configuration files: the same ports as road_stage, vehicle_stage and occupant_stage, and
// the same arithmetic (the vehicle's and occupants' linear systems through linear::make_stepper,
// read out as y = C x + D u), so that the FMU and `busride simulate` agree bit for bit at the
// scenario's step. Unlike those stages they take any step h: the linear systems are discretised
// for each step length met (exact discretisation holds for a first-order-hold input of any
// length), and the road is a table on the scenario's step grid, interpolated linearly between.
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "busride/evaluator/metrics.hpp"
#include "busride/fmu/model_data.hpp"
#include "busride/linear/linear_system.hpp"
#include "busride/stage/stage.hpp"

namespace busride::fmu {

// A saved FMU state as bytes: values in this machine's layout (an FMU state is restored by the
// same FMU library), arrays with their length.
struct state_writer {
  std::string bytes;
  template <class T>
  void put(const T& v) {
    bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  template <class T>
  void put_all(std::span<const T> v) {
    put(static_cast<std::uint64_t>(v.size()));
    bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
};
// Reads what state_writer wrote; throws std::invalid_argument for bytes that end early or hold
// an array of another length than the one it fills.
struct state_reader {
  std::string_view bytes;
  std::size_t at = 0;
  void need(std::size_t n) const;
  template <class T>
  T get() {
    T v;
    need(sizeof v);
    std::memcpy(&v, bytes.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
  template <class T>
  void get_all(std::span<T> into) {
    if (get<std::uint64_t>() != into.size())
      throw std::invalid_argument("the FMU state holds another model's values");
    need(into.size() * sizeof(T));
    std::memcpy(into.data(), bytes.data() + at, into.size() * sizeof(T));
    at += into.size() * sizeof(T);
  }
  template <class T>
  std::vector<T> get_vector(std::size_t size) {
    std::vector<T> v(size);
    get_all(std::span<T>(v));
    return v;
  }
};

// A stage whose state an FMU saves and restores (fmi2GetFMUstate, fmi2SerializeFMUstate).
class fmu_stage : public ::busride::stage::stage {
 public:
  virtual void save(state_writer& out) const = 0;
  virtual void restore(state_reader& in) = 0;
};

// A linear system M q̈ + C q̇ + K q = G u with its read-out y = C x + D u, stepped with the
// first-order hold over steps of any length (a stepper per length, the state carried over).
class linear_block {
 public:
  linear_block(const linear::second_order_system& sys, linear::output_map out,
               linear::integrator method, common::time_ns step);
  void reset(const Eigen::VectorXd& x0);
  void advance(common::time_ns h, const Eigen::VectorXd& u_begin, const Eigen::VectorXd& u_end);
  const Eigen::VectorXd& state() const { return current_->state(); }
  Eigen::VectorXd respond(const Eigen::VectorXd& u) const {
    return out_.c * current_->state() + out_.d * u;
  }
  int inputs() const { return static_cast<int>(ss_.b.cols()); }

 private:
  linear::state_space ss_;
  linear::output_map out_;
  linear::integrator method_;
  common::time_ns step_;
  std::map<common::time_ns, std::unique_ptr<linear::stepper>> steppers_;
  linear::stepper* current_ = nullptr;
};

// The road as a table of wheel_input on the step grid (rows t = k·step from 0).
class table_road_stage final : public fmu_stage {
 public:
  explicit table_road_stage(const model_data& d);
  std::string_view kind() const override { return "road"; }
  void initialize(common::time_ns t0, std::span<const ::busride::stage::input_values>) override;
  void do_step(common::time_ns t, common::time_ns h,
               std::span<const ::busride::stage::input_values>) override;
  std::span<const double> output(std::size_t) const override { return now_; }

  void save(state_writer& out) const override;
  void restore(state_reader& in) override;

 private:
  void sample_at(common::time_ns t);
  Eigen::MatrixXd table_;
  common::time_ns step_;
  std::vector<double> now_;
};

// vehicle_stage's ports and arithmetic on the resolved system.
class linear_vehicle_stage final : public fmu_stage {
 public:
  explicit linear_vehicle_stage(const model_data& d);
  std::string_view kind() const override { return "vehicle"; }
  void initialize(common::time_ns t0, std::span<const ::busride::stage::input_values> in) override;
  void do_step(common::time_ns t, common::time_ns h,
               std::span<const ::busride::stage::input_values> in) override;
  std::span<const double> output(std::size_t port) const override;
  // The floor motion with the inputs u (at the last time stepped to) replaced: the direct
  // feedthrough an FMU output shows after fmi2SetReal of an input.
  void respond(std::span<const double> wheel_input, std::span<const double> forces);

  void save(state_writer& out) const override;
  void restore(state_reader& in) override;

 private:
  Eigen::VectorXd input(const Eigen::VectorXd& wheel, const Eigen::VectorXd& forces) const;
  void publish(const Eigen::VectorXd& y);
  linear_block block_;
  std::size_t mounts_;
  bool two_way_;
  Eigen::VectorXd u_k_, u_k1_, f_k_;
  std::vector<double> floor_;
};

// occupant_stage's ports and arithmetic (floor acceleration input, relative coordinates).
class linear_occupant_stage final : public fmu_stage {
 public:
  // `seats`: the seats it serves (one block each).
  linear_occupant_stage(const model_data& d, const std::vector<std::string>& seats);
  std::string_view kind() const override { return "occupant"; }
  void initialize(common::time_ns t0, std::span<const ::busride::stage::input_values> in) override;
  void do_step(common::time_ns t, common::time_ns h,
               std::span<const ::busride::stage::input_values> in) override;
  std::span<const double> output(std::size_t port) const override {
    return port == 0 ? std::span<const double>(body_) : std::span<const double>(force_);
  }
  // As linear_vehicle_stage::respond: the outputs with the floor input at the last time replaced.
  void respond(std::span<const double> floor);

  void save(state_writer& out) const override;
  void restore(state_reader& in) override;

 private:
  void publish(std::size_t seat, const Eigen::VectorXd& y);
  std::vector<linear_block> seats_;
  std::size_t points_;
  std::vector<double> body_, force_;
};

// The running ISO 2631-1 figures (Wk, vertical) of every seat's body points over the samples so
// far: output "rating" per seat, signals <point>.a_w and <point>.vdv. It samples at t = k·step
// only (a step that ends between leaves the figures as they were).
class running_rating_stage final : public fmu_stage {
 public:
  running_rating_stage(const std::vector<std::string>& seats,
                       const std::vector<std::string>& points, common::time_ns step);
  std::string_view kind() const override { return "rating"; }
  void initialize(common::time_ns t0, std::span<const ::busride::stage::input_values> in) override;
  void do_step(common::time_ns t, common::time_ns h,
               std::span<const ::busride::stage::input_values> in) override;
  std::span<const double> output(std::size_t) const override { return figures_; }

  void save(state_writer& out) const override;
  void restore(state_reader& in) override;

 private:
  void record(std::span<const double> body);
  std::size_t seats_, points_;
  common::time_ns step_;
  double fs_hz_;
  std::vector<evaluator::channel_accumulator> channels_;
  std::vector<double> figures_;
};

}  // namespace busride::fmu
