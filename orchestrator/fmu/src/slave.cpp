#include "busride/fmu/slave.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "busride/fmu/fmu_stages.hpp"

namespace busride::fmu {
namespace {

std::string unit_of(const std::string& signal) {
  if (signal.ends_with(".vel_z") || signal == "vel_z") return "m/s";
  if (signal.ends_with("acc_z") || signal.ends_with("acc_x") || signal.ends_with("acc_y") ||
      signal.ends_with(".a_w"))
    return "m/s2";
  if (signal.ends_with("force_z")) return "N";
  if (signal.ends_with(".vdv")) return "m/s1.75";
  return "m";
}

variable output(std::string name, std::size_t stage, std::size_t port, std::size_t index,
                std::string description) {
  variable v;
  v.unit = unit_of(name);
  v.name = std::move(name);
  v.kind = causality::output;
  v.stage = stage;
  v.port = port;
  v.index = index;
  v.description = std::move(description);
  return v;
}

variable input(std::string name, std::size_t port, std::size_t index, std::string description) {
  auto v = output(std::move(name), 0, port, index, std::move(description));
  v.kind = causality::input;
  return v;
}

// The inputs (indices among `vars`, in the order of the D matrix's columns) with a non-zero
// direct feedthrough into row `row` of the read-out.
std::vector<std::size_t> fed_through(const Eigen::MatrixXd& d, Eigen::Index row,
                                     const std::vector<std::size_t>& input_columns) {
  std::vector<std::size_t> deps;
  for (Eigen::Index k = 0; k < d.cols(); ++k)
    if (d(row, k) != 0.0) deps.push_back(input_columns.at(static_cast<std::size_t>(k)));
  return deps;
}

}  // namespace

std::vector<variable> variables_of(const model_data& d) {
  const auto& kind = d.name("kind");
  std::vector<variable> vars;
  const auto& floor = stage::floor_motion_signals();
  if (kind == "road") {
    const auto signals = stage::wheel_input_signals(d.names("contacts"));
    for (std::size_t j = 0; j < signals.size(); ++j)
      vars.push_back(
          output(signals[j], 0, 0, j, "road at the wheel contact, as the vehicle sees it"));
  } else if (kind == "vehicle") {
    const auto& seats = d.names("seats");
    const auto wheel = stage::wheel_input_signals(d.names("contacts"));
    const bool two_way = d.number("two_way") != 0;
    for (std::size_t i = 0; i < seats.size(); ++i)
      for (std::size_t j = 0; j < floor.size(); ++j)
        vars.push_back(output(seats[i] + ".floor." + floor[j], 0, 0, i * floor.size() + j,
                              "floor motion at the seat mount"));
    std::vector<std::size_t> columns;
    for (std::size_t j = 0; j < wheel.size(); ++j) {
      columns.push_back(vars.size());
      vars.push_back(input(wheel[j], 0, j, "road at the wheel contact"));
    }
    if (two_way)
      for (std::size_t i = 0; i < seats.size(); ++i) {
        columns.push_back(vars.size());
        vars.push_back(input(seats[i] + ".seat.force_z", 1, i,
                             "force of the seat on the floor, positive up (held over a step)"));
      }
    const auto& dm = d.matrix("vehicle.out.D");
    const auto n = static_cast<Eigen::Index>(seats.size());
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < 5; ++j) {
        const Eigen::Index row = j < 3 ? 3 * i + j : 3 * n + 2 * i + (j - 3);
        vars[static_cast<std::size_t>(5 * i + j)].depends_on = fed_through(dm, row, columns);
      }
  } else if (kind == "occupant") {
    const auto& points = d.names("points");
    for (std::size_t j = 0; j < points.size(); ++j)
      vars.push_back(output(points[j] + ".acc_z", 0, 0, j, "absolute vertical acceleration"));
    vars.push_back(output("seat.force_z", 0, 1, 0, "force of the seat on the floor, positive up"));
    const auto first_input = vars.size();
    // floor_motion's layout is z, vel_z, acc_z; the model reads acc_z (relative coordinates).
    vars.push_back(input("floor.acc_z", 0, 2, "floor acceleration at the seat mount"));
    vars.push_back(input("floor.vel_z", 0, 1, "floor velocity at the seat mount (not used)"));
    vars.push_back(input("floor.z", 0, 0, "floor displacement at the seat mount (not used)"));
    const auto& dm = d.matrix("occupant.out.D");
    for (std::size_t j = 0; j < first_input; ++j)
      vars[j].depends_on = fed_through(dm, static_cast<Eigen::Index>(j), {first_input});
    variable mass;
    mass.name = "total_mass_kg";
    mass.kind = causality::local;
    mass.unit = "kg";
    mass.start = d.number("occupant.mass_kg");
    mass.description = "the mass that moves with the floor (what the vehicle carries)";
    vars.push_back(mass);
  } else if (kind == "chain") {
    const auto& seats = d.names("seats");
    const auto& points = d.names("points");
    for (std::size_t i = 0; i < seats.size(); ++i) {
      for (std::size_t j = 0; j < floor.size(); ++j)
        vars.push_back(output(seats[i] + ".floor." + floor[j], 1, 0, i * floor.size() + j,
                              "floor motion at the seat mount"));
      for (std::size_t p = 0; p < points.size(); ++p)
        vars.push_back(output(seats[i] + "." + points[p] + ".acc_z", 2, 0, i * points.size() + p,
                              "absolute vertical acceleration"));
      vars.push_back(output(seats[i] + ".seat.force_z", 2, 1, i,
                            "force of the seat on the floor, positive up"));
    }
    for (std::size_t i = 0; i < seats.size(); ++i)
      for (std::size_t p = 0; p < points.size(); ++p) {
        const auto at = 2 * (i * points.size() + p);
        vars.push_back(output(seats[i] + "." + points[p] + ".a_w", 3, 0, at,
                              "ISO 2631-1 weighted r.m.s. (Wk) over the time simulated so far"));
        vars.push_back(
            output(seats[i] + "." + points[p] + ".vdv", 3, 0, at + 1,
                   "ISO 2631-1 vibration dose value (Wk) over the time simulated so far"));
      }
  } else {
    throw std::runtime_error("the FMU's model data: unknown kind '" + kind + "'");
  }
  return vars;
}

slave::slave(model_data d)
    : kind_(d.name("kind")),
      data_(std::move(d)),
      variables_(variables_of(data_)),
      step_(static_cast<common::time_ns>(data_.number("step_ns"))),
      data_hash_(std::hash<std::string>{}(write_model_data(data_))) {
  if (step_ <= 0) throw std::runtime_error("the FMU's model data: step_ns must be positive");
  for (const auto& v : variables_) inputs_ += v.kind == causality::input;
  build();
  reset();
}

slave::~slave() = default;

void slave::build() {
  single_.reset();
  chain_.reset();
  if (kind_ == "road") {
    single_ = std::make_unique<table_road_stage>(data_);
  } else if (kind_ == "vehicle") {
    single_ = std::make_unique<linear_vehicle_stage>(data_);
  } else if (kind_ == "occupant") {
    single_ = std::make_unique<linear_occupant_stage>(data_, std::vector<std::string>{"seat"});
  } else {
    const auto& seats = data_.names("seats");
    std::vector<std::unique_ptr<stage::stage>> stages;
    stages.push_back(std::make_unique<table_road_stage>(data_));
    stages.push_back(std::make_unique<linear_vehicle_stage>(data_));
    stages.push_back(std::make_unique<linear_occupant_stage>(data_, seats));
    stages.push_back(std::make_unique<running_rating_stage>(seats, data_.names("points"), step_));
    chain_ = std::make_unique<stage::stage_chain>(std::move(stages));
  }
  stages_.clear();
  if (single_) stages_.push_back(dynamic_cast<fmu_stage*>(single_.get()));
  for (std::size_t i = 0; chain_ && i < chain_->size(); ++i)
    stages_.push_back(dynamic_cast<fmu_stage*>(&chain_->at(i)));
  begin_.clear();
  end_.clear();
  if (single_)
    for (const auto& p : single_->inputs()) {
      begin_.emplace_back(p.size(), 0.0);
      end_.emplace_back(p.size(), 0.0);
    }
}

void slave::reset() {
  u_.assign(variables_.size(), 0.0);
  du_.assign(variables_.size(), 0.0);
  for (std::size_t i = 0; i < variables_.size(); ++i) u_[i] = variables_[i].start;
  initialized_ = stale_ = stepped_ = false;
  t0_ = t_ = 0;
}

namespace {
const variable& checked(const std::vector<variable>& vars, std::size_t vr) {
  if (vr >= vars.size())
    throw std::invalid_argument("no variable has value reference " + std::to_string(vr) +
                                " (0 to " + std::to_string(vars.size() - 1) + ")");
  return vars[vr];
}
}  // namespace

void slave::set(std::size_t vr, double value) {
  const auto& v = checked(variables_, vr);
  if (v.kind != causality::input)
    throw std::invalid_argument("'" + v.name + "' is an " +
                                (v.kind == causality::output ? "output" : "constant") +
                                ", not an input");
  if (!std::isfinite(value))
    throw std::invalid_argument("'" + v.name + "' = " + std::to_string(value) +
                                " is not a finite number");
  u_[vr] = value;
  stale_ = true;
}

void slave::set_derivative(std::size_t vr, double value) {
  const auto& v = checked(variables_, vr);
  if (v.kind != causality::input) throw std::invalid_argument("'" + v.name + "' is not an input");
  if (!std::isfinite(value))
    throw std::invalid_argument("the derivative of '" + v.name + "' is not a finite number");
  du_[vr] = value;
}

// Input values of single_'s ports at t (begin_) and t + h (end_: value + derivative · h).
void slave::step_stages(common::time_ns h) {
  const double h_s = common::to_seconds(h);
  for (std::size_t i = 0; i < variables_.size(); ++i) {
    const auto& v = variables_[i];
    if (v.kind != causality::input) continue;
    begin_[v.port][v.index] = u_[i];
    end_[v.port][v.index] = u_[i] + du_[i] * h_s;
  }
  std::vector<stage::input_values> in;
  for (std::size_t p = 0; p < begin_.size(); ++p) in.push_back({begin_[p], end_[p]});
  single_->do_step(t_, h, in);
}

void slave::initialize(common::time_ns t0) {
  if (kind_ == "chain" && t0 % step_ != 0)
    throw std::invalid_argument("the chain FMU starts on its step grid (a multiple of " +
                                std::to_string(common::to_seconds(step_)) + " s)");
  build();
  t0_ = t_ = t0;
  if (chain_) {
    chain_->initialize(t0);
  } else {
    for (std::size_t i = 0; i < variables_.size(); ++i)
      if (variables_[i].kind == causality::input)
        begin_[variables_[i].port][variables_[i].index] = u_[i];
    std::vector<stage::input_values> in;
    for (const auto& b : begin_) in.push_back({b, b});
    single_->initialize(t0, in);
  }
  initialized_ = true;
  stale_ = stepped_ = false;
}

void slave::do_step(common::time_ns t, common::time_ns h) {
  if (!initialized_) throw std::logic_error("fmi2DoStep before initialization");
  if (t != t_)
    throw std::invalid_argument(
        "at t = " + std::to_string(common::to_seconds(t)) +
        " s, but the FMU is at t = " + std::to_string(common::to_seconds(t_)) + " s");
  if (h <= 0) throw std::invalid_argument("the step size must be positive");
  if (kind_ == "road" || kind_ == "chain") {
    const auto last = static_cast<common::time_ns>(data_.matrix("road.table").rows() - 1) * step_;
    if (t_ + h > last)
      throw std::invalid_argument("to t = " + std::to_string(common::to_seconds(t_ + h)) +
                                  " s: the road baked into this FMU ends at " +
                                  std::to_string(common::to_seconds(last)) +
                                  " s (export it with a longer --duration-s)");
  }
  if (chain_) {
    // Subdivided at the scenario's step grid, where the rating samples: a multiple of the step
    // steps exactly as simulate does; any other h ends with a part of a step.
    for (common::time_ns at = t_, end = t_ + h; at < end;) {
      const auto next = std::min(end, (at / step_ + 1) * step_);
      chain_->do_step(at, next - at);
      at = next;
    }
  } else {
    step_stages(h);
  }
  t_ += h;
  stale_ = false;
  stepped_ = true;
}

void slave::refresh() {
  if (!stale_ || !initialized_) return;
  stale_ = false;
  // Before the first step the outputs follow the inputs by initializing again.
  if (!stepped_) return initialize(t0_);
  for (std::size_t i = 0; i < variables_.size(); ++i)
    if (variables_[i].kind == causality::input)
      end_[variables_[i].port][variables_[i].index] = u_[i];
  if (auto* v = dynamic_cast<linear_vehicle_stage*>(single_.get()))
    v->respond(end_[0],
               end_.size() > 1 ? std::span<const double>(end_[1]) : std::span<const double>());
  else if (auto* o = dynamic_cast<linear_occupant_stage*>(single_.get()))
    o->respond(end_[0]);
}

double slave::get(std::size_t vr) {
  const auto& v = checked(variables_, vr);
  if (v.kind != causality::output) return u_[vr];
  if (!initialized_) initialize(t0_);
  refresh();
  if (chain_) return chain_->at(v.stage).output(v.port)[v.index];
  return single_->output(v.port)[v.index];
}

namespace {
constexpr char state_magic[] = "busride-fmu-state 2";
}  // namespace

std::string slave::save() const {
  state_writer out;
  out.bytes.assign(state_magic, sizeof state_magic);
  out.put(data_hash_);
  out.put(static_cast<std::uint8_t>(initialized_));
  out.put(static_cast<std::uint8_t>(stale_));
  out.put(static_cast<std::uint8_t>(stepped_));
  out.put(t0_);
  out.put(t_);
  out.put_all(std::span<const double>(u_));
  out.put_all(std::span<const double>(du_));
  if (initialized_)
    for (const auto* s : stages_) s->save(out);
  return std::move(out.bytes);
}

void slave::apply(const std::string& bytes) {
  state_reader in{bytes};
  in.need(sizeof state_magic);
  if (std::memcmp(bytes.data(), state_magic, sizeof state_magic) != 0)
    throw std::invalid_argument("not a busride FMU state");
  in.at = sizeof state_magic;
  if (in.get<std::uint64_t>() != data_hash_)
    throw std::invalid_argument("the FMU state belongs to another model");
  initialized_ = in.get<std::uint8_t>() != 0;
  stale_ = in.get<std::uint8_t>() != 0;
  stepped_ = in.get<std::uint8_t>() != 0;
  t0_ = in.get<common::time_ns>();
  t_ = in.get<common::time_ns>();
  in.get_all(std::span<double>(u_));
  in.get_all(std::span<double>(du_));
  if (initialized_)
    for (auto* s : stages_) s->restore(in);
  if (in.at != bytes.size()) throw std::invalid_argument("the FMU state has bytes left over");
}

// All or nothing: bytes that fail half-way leave the state as it was.
void slave::restore(const std::string& bytes) {
  const auto before = save();
  try {
    apply(bytes);
  } catch (...) {
    apply(before);
    throw;
  }
}

}  // namespace busride::fmu
