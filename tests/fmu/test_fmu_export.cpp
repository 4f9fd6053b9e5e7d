// busride's exported FMUs run by a master of its own (fmi2_master.hpp: dlopen and the FMI 2.0 C
// functions, not busride's importer): the chain FMU against `busride simulate`'s in-process
// chain, road + vehicle + occupant FMUs under the first-order-hold master of the README, state
// save and restore, two instances, fmi2Error on bad calls, and modelDescription.xml against the
// rules of the FMI 2.0 standard.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "busride/chain/chain.hpp"
#include "busride/fmu/export.hpp"
#include "fmi2_master.hpp"

namespace {
namespace fs = std::filesystem;
using busride::common::scenario;

scenario test_scenario(bool two_way = false) {
  scenario s;
  if (two_way) s.coupling_mode = busride::common::coupling::two_way;
  s.id = "fmu-test";
  s.seats = {"front_passenger", "row3"};
  s.speed_kmh = 36.0;
  s.duration_ns = busride::common::ns_per_second / 2;
  s.road.mutable_iso8608()->set_road_class("C");
  return s;
}

const fs::path& work() {
  static const fs::path dir = [] {
    auto d = fs::temp_directory_path() / ("busride-fmu-test-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

struct cleanup : ::testing::Environment {
  void TearDown() override { fs::remove_all(work()); }
};
const auto* const registered = ::testing::AddGlobalTestEnvironment(new cleanup);

// Each kind exported once, unpacked and loaded once.
const master::fmu& exported(const std::string& kind, bool two_way = false) {
  static std::map<std::string, std::unique_ptr<master::fmu>> loaded;
  const auto name = kind + (two_way ? "-two-way" : "");
  auto& f = loaded[name];
  if (!f) {
    const auto file = work() / (name + ".fmu");
    busride::fmu::export_fmu(test_scenario(two_way), kind, file);
    f = std::make_unique<master::fmu>(file, work() / name);
  }
  return *f;
}

const busride::orchestration::timeseries& reference(bool two_way = false) {
  static const auto one_way = busride::orchestration::run_in_process(test_scenario(false));
  static const auto both_ways = busride::orchestration::run_in_process(test_scenario(true));
  return two_way ? both_ways : one_way;
}

// max |a − b| over the column's peak |b|.
double relative_error(const std::vector<double>& a, const std::vector<double>& b) {
  double peak = 0, worst = 0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    peak = std::max(peak, std::abs(b[i]));
    worst = std::max(worst, std::abs(a[i] - b[i]));
  }
  return peak > 0 ? worst / peak : worst;
}

constexpr double h = 1e-3;

double run_chain(bool two_way, master::instance& in) {
  const auto& f = in.f;
  const auto& ref = reference(two_way);
  in.initialize();
  const auto vrs = master::vrs_of(f, ref.names);  // every simulate column by the same name
  std::vector<std::vector<double>> got(ref.columns());
  for (std::size_t k = 0; k < ref.rows(); ++k) {
    if (k > 0) {
      EXPECT_EQ(in.step(static_cast<double>(k - 1) * h, h), fmi2OK);
    }
    const auto y = in.get(vrs);
    for (std::size_t c = 0; c < y.size(); ++c) got[c].push_back(y[c]);
  }
  double worst = 0;
  for (std::size_t c = 0; c < ref.columns(); ++c) {
    const auto e = relative_error(got[c], ref.column(ref.names[c]));
    EXPECT_LE(e, 1e-12) << ref.names[c];
    worst = std::max(worst, e);
  }
  return worst;
}

TEST(fmu_export, chain_fmu_reproduces_simulate) {
  const auto& f = exported("chain");
  master::instance in(f);
  ASSERT_NE(in.c, nullptr);
  const double worst = run_chain(false, in);
  master::instance two_way(exported("chain", true), "two-way");
  std::printf("chain FMU vs simulate: worst column error / peak %.3g one-way, %.3g two-way\n",
              worst, run_chain(true, two_way));
  // The running a_w and VDV at the end are the run's ISO 2631-1 figures.
  busride::orchestration::timeseries_collector sink;
  const auto metrics = busride::orchestration::run_in_process(test_scenario(), sink,
                                                              {.states = false, .rate = true});
  int compared = 0;
  for (const auto& m : metrics) {
    if (m.point == "floor" || (m.metric != "a_w" && m.metric != "vdv")) continue;
    const auto value = in.get({f.vr(m.seat + "." + m.point + "." + m.metric)})[0];
    EXPECT_NEAR(value, m.value, 1e-12 * m.value) << m.seat << "." << m.point << "." << m.metric;
    ++compared;
  }
  EXPECT_EQ(compared, 2 * 2 * 4);  // seats × {a_w, vdv} × points
}

// The README's master: road → vehicle → one occupant per seat at h; each input set to its value
// at t_k and (first_order) its derivative to (u(t_k+1) − u(t_k)) / h from the upstream output
// for t_k+1. Returns the simulate columns it reproduces. Two-way: the seat forces at t_k go into
// the vehicle, held over the step.
std::map<std::string, std::vector<double>> run_separate(bool first_order, bool two_way = false) {
  const auto s = test_scenario(two_way);
  const auto& road_f = exported("road");
  const auto& vehicle_f = exported("vehicle", two_way);
  const auto& occupant_f = exported("occupant");
  master::instance road(road_f, "road"), vehicle(vehicle_f, "vehicle");
  std::vector<std::unique_ptr<master::instance>> seats;
  for (const auto& seat : s.seats)
    seats.push_back(std::make_unique<master::instance>(occupant_f, seat));
  const auto road_out = road_f.with_causality("output");
  const auto road_vr = master::vrs_of(road_f, road_out);
  const auto wheel_vr = master::vrs_of(vehicle_f, road_out);  // the vehicle's inputs, same names
  std::vector<std::string> floor_names;
  for (const auto& seat : s.seats)
    for (const char* q : {"z", "vel_z", "acc_z", "acc_x", "acc_y"})
      floor_names.push_back(seat + ".floor." + q);
  const auto floor_vr = master::vrs_of(vehicle_f, floor_names);
  const auto body_names = occupant_f.with_causality("output");
  const auto body_vr = master::vrs_of(occupant_f, body_names);
  const auto floor_in = master::vrs_of(occupant_f, {"floor.acc_z", "floor.vel_z", "floor.z"});
  std::vector<std::string> force_names;
  for (const auto& seat : s.seats) force_names.push_back(seat + ".seat.force_z");
  const auto force_in = two_way ? master::vrs_of(vehicle_f, force_names) : std::vector<unsigned>{};
  const auto force_out = occupant_f.vr("seat.force_z");
  std::vector<double> forces(s.seats.size(), 0.0);
  auto floor_of = [&](const std::vector<double>& y, std::size_t seat) {
    return std::vector<double>{y[5 * seat + 2], y[5 * seat + 1], y[5 * seat]};
  };
  auto slope = [&](const std::vector<double>& a, const std::vector<double>& b) {
    std::vector<double> d(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) d[i] = first_order ? (b[i] - a[i]) / h : 0.0;
    return d;
  };
  std::map<std::string, std::vector<double>> columns;
  auto record = [&](const std::vector<double>& floor, std::size_t seat,
                    const std::vector<double>& body) {
    for (std::size_t j = 0; j < 5; ++j)
      columns[floor_names[5 * seat + j]].push_back(floor[5 * seat + j]);
    for (std::size_t j = 0; j < body_names.size(); ++j)
      columns[s.seats[seat] + "." + body_names[j]].push_back(body[j]);
  };

  road.initialize();
  auto u = road.get(road_vr);
  vehicle.setup();
  vehicle.enter();
  vehicle.set(wheel_vr, u);
  vehicle.exit();
  auto y = vehicle.get(floor_vr);
  for (std::size_t i = 0; i < seats.size(); ++i) {
    seats[i]->setup();
    seats[i]->enter();
    seats[i]->set(floor_in, floor_of(y, i));
    seats[i]->exit();
    record(y, i, seats[i]->get(body_vr));
    forces[i] = seats[i]->get({force_out})[0];
  }
  for (busride::common::step_index k = 0; k < s.steps(); ++k) {
    const double t = static_cast<double>(k) * h;
    EXPECT_EQ(road.step(t, h), fmi2OK);
    const auto u_next = road.get(road_vr);
    vehicle.set(wheel_vr, u);
    vehicle.set_derivatives(wheel_vr, slope(u, u_next));
    if (two_way) vehicle.set(force_in, forces);
    EXPECT_EQ(vehicle.step(t, h), fmi2OK);
    const auto y_next = vehicle.get(floor_vr);
    for (std::size_t i = 0; i < seats.size(); ++i) {
      seats[i]->set(floor_in, floor_of(y, i));
      seats[i]->set_derivatives(floor_in, slope(floor_of(y, i), floor_of(y_next, i)));
      EXPECT_EQ(seats[i]->step(t, h), fmi2OK);
      record(y_next, i, seats[i]->get(body_vr));
      forces[i] = seats[i]->get({force_out})[0];
    }
    u = u_next;
    y = y_next;
  }
  return columns;
}

// The worst column's error over its peak, and its name.
std::pair<double, std::string> worst_column(
    const std::map<std::string, std::vector<double>>& columns, bool two_way = false) {
  std::pair<double, std::string> worst{0.0, ""};
  for (const auto& [name, values] : columns)
    worst = std::max(worst, {relative_error(values, reference(two_way).column(name)), name});
  return worst;
}

double worst_against_simulate(const std::map<std::string, std::vector<double>>& columns,
                              bool two_way = false) {
  return worst_column(columns, two_way).first;
}

TEST(fmu_export, road_vehicle_occupant_fmus_reproduce_simulate_with_first_order_hold) {
  const auto columns = run_separate(true);
  EXPECT_EQ(columns.size(), reference().columns());  // every column of simulate
  for (const auto& [name, values] : columns)
    EXPECT_LE(relative_error(values, reference().column(name)), 1e-9) << name;
  const double foh = worst_against_simulate(columns);
  const auto zoh_columns = run_separate(false);
  const auto [zoh, zoh_name] = worst_column(zoh_columns);
  std::printf(
      "road+vehicle+occupant FMUs vs simulate, worst column error / peak: first-order "
      "hold %.3g, zero-order hold %.3g (%s; head.acc_z %.3g)\n",
      foh, zoh, zoh_name.c_str(),
      relative_error(zoh_columns.at("row3.head.acc_z"), reference().column("row3.head.acc_z")));
  EXPECT_GT(zoh, 1e-3);  // holding the inputs over the step is a different (cruder) coupling
  // Two-way: the vehicle's seat-force inputs.
  const double two_way = worst_against_simulate(run_separate(true, true), true);
  EXPECT_LE(two_way, 1e-9);
  // ... where the seat forces matter: one-way differs.
  EXPECT_GT(worst_against_simulate(columns, true), 1e-6);
  std::printf("two-way, first-order hold: %.3g\n", two_way);
}

TEST(fmu_export, state_round_trip_reruns_the_same_outputs) {
  const auto& f = exported("chain");
  master::instance in(f), other(f, "other");
  in.initialize();
  other.initialize();
  const auto vrs = master::vrs_of(f, f.with_causality("output"));
  for (int k = 0; k < 100; ++k) ASSERT_EQ(in.step(k * h, h), fmi2OK);
  fmi2FMUstate state = nullptr;
  ASSERT_EQ(f.fn<fmi2GetFMUstateTYPE>("fmi2GetFMUstate")(in.c, &state), fmi2OK);
  auto run = [&](master::instance& i) {
    std::vector<double> out;
    for (int k = 100; k < 150; ++k) {
      EXPECT_EQ(i.step(k * h, h), fmi2OK);
      for (double v : i.get(vrs)) out.push_back(v);
    }
    return out;
  };
  const auto first = run(in);
  ASSERT_EQ(f.fn<fmi2SetFMUstateTYPE>("fmi2SetFMUstate")(in.c, state), fmi2OK);
  EXPECT_EQ(run(in), first);
  // Serialized, read back into another instance, and run there.
  size_t size = 0;
  ASSERT_EQ(f.fn<fmi2SerializedFMUstateSizeTYPE>("fmi2SerializedFMUstateSize")(in.c, state, &size),
            fmi2OK);
  std::printf("chain FMU state: %zu bytes\n", size);
  std::vector<fmi2Byte> bytes(size);
  ASSERT_EQ(
      f.fn<fmi2SerializeFMUstateTYPE>("fmi2SerializeFMUstate")(in.c, state, bytes.data(), size),
      fmi2OK);
  fmi2FMUstate copy = nullptr;
  ASSERT_EQ(f.fn<fmi2DeSerializeFMUstateTYPE>("fmi2DeSerializeFMUstate")(other.c, bytes.data(),
                                                                         size, &copy),
            fmi2OK);
  ASSERT_EQ(f.fn<fmi2SetFMUstateTYPE>("fmi2SetFMUstate")(other.c, copy), fmi2OK);
  EXPECT_EQ(run(other), first);
  // Damaged bytes are refused.
  bytes[0] ^= 1;
  fmi2FMUstate bad = nullptr;
  EXPECT_EQ(f.fn<fmi2DeSerializeFMUstateTYPE>("fmi2DeSerializeFMUstate")(other.c, bytes.data(),
                                                                         size, &bad),
            fmi2Error);
  f.fn<fmi2FreeFMUstateTYPE>("fmi2FreeFMUstate")(in.c, &state);
  f.fn<fmi2FreeFMUstateTYPE>("fmi2FreeFMUstate")(other.c, &copy);
  EXPECT_EQ(state, nullptr);
  // fmi2Reset: the same run again from the start.
  master::instance fresh(f, "fresh");
  fresh.initialize();
  ASSERT_EQ(f.fn<fmi2ResetTYPE>("fmi2Reset")(in.c), fmi2OK);
  in.initialize();
  for (int k = 0; k < 20; ++k) {
    ASSERT_EQ(in.step(k * h, h), fmi2OK);
    ASSERT_EQ(fresh.step(k * h, h), fmi2OK);
  }
  EXPECT_EQ(in.get(vrs), fresh.get(vrs));
}

// An FMU with inputs: the inputs, their derivatives and the outputs' feedthrough come back with
// the state; its size does not grow with the steps.
TEST(fmu_export, vehicle_state_round_trip_with_inputs) {
  const auto& f = exported("vehicle");
  master::instance in(f);
  in.initialize();
  const auto wheel = master::vrs_of(f, f.with_causality("input"));
  const auto floor = master::vrs_of(f, f.with_causality("output"));
  auto drive = [&](int k) {
    std::vector<double> u, du;
    for (std::size_t i = 0; i < wheel.size(); ++i) {
      u.push_back(0.01 * std::sin(0.02 * k + static_cast<double>(i)));
      du.push_back(0.2 * std::cos(0.02 * k + static_cast<double>(i)));
    }
    EXPECT_EQ(in.set(wheel, u), fmi2OK);
    EXPECT_EQ(in.set_derivatives(wheel, du), fmi2OK);
  };
  auto state_size = [&] {
    fmi2FMUstate s = nullptr;
    size_t size = 0;
    EXPECT_EQ(f.fn<fmi2GetFMUstateTYPE>("fmi2GetFMUstate")(in.c, &s), fmi2OK);
    f.fn<fmi2SerializedFMUstateSizeTYPE>("fmi2SerializedFMUstateSize")(in.c, s, &size);
    f.fn<fmi2FreeFMUstateTYPE>("fmi2FreeFMUstate")(in.c, &s);
    return size;
  };
  for (int k = 0; k < 50; ++k) {
    drive(k);
    ASSERT_EQ(in.step(k * h, h), fmi2OK);
  }
  const auto size_at_50 = state_size();
  std::printf("vehicle FMU state: %zu bytes\n", size_at_50);
  drive(50);  // set, not yet stepped: part of the state
  fmi2FMUstate state = nullptr;
  ASSERT_EQ(f.fn<fmi2GetFMUstateTYPE>("fmi2GetFMUstate")(in.c, &state), fmi2OK);
  auto run = [&] {
    std::vector<double> out = in.get(floor);  // the feedthrough of the inputs set
    for (int k = 50; k < 80; ++k) {
      if (k > 50) drive(k);
      EXPECT_EQ(in.step(k * h, h), fmi2OK);
      for (double v : in.get(floor)) out.push_back(v);
    }
    return out;
  };
  const auto first = run();
  EXPECT_EQ(state_size(), size_at_50);
  ASSERT_EQ(f.fn<fmi2SetFMUstateTYPE>("fmi2SetFMUstate")(in.c, state), fmi2OK);
  EXPECT_EQ(run(), first);
  f.fn<fmi2FreeFMUstateTYPE>("fmi2FreeFMUstate")(in.c, &state);
}

// Two-way, a seat force acts on the floor at once: modelDescription says the floor acceleration
// depends on it, and an output read after fmi2SetReal shows it (in initialization mode and after
// a step).
TEST(fmu_export, outputs_follow_the_inputs_they_depend_on) {
  const auto& f = exported("vehicle", true);
  const auto force = f.vr("row3.seat.force_z");
  const auto acc = f.vr("row3.floor.acc_z");
  const auto* outputs = f.description.FirstChildElement("fmiModelDescription")
                            ->FirstChildElement("ModelStructure")
                            ->FirstChildElement("Outputs");
  std::string deps;
  for (const auto* u = outputs->FirstChildElement("Unknown"); u;
       u = u->NextSiblingElement("Unknown"))
    if (u->UnsignedAttribute("index") == acc + 1) deps = u->Attribute("dependencies");
  EXPECT_NE((" " + deps + " ").find(" " + std::to_string(force + 1) + " "), std::string::npos)
      << deps;
  master::instance in(f);
  ASSERT_EQ(in.setup(), fmi2OK);
  ASSERT_EQ(in.enter(), fmi2OK);
  const double at_rest = in.get({acc})[0];
  ASSERT_EQ(in.set({force}, {-700.0}), fmi2OK);
  const double pushed = in.get({acc})[0];
  EXPECT_NE(pushed, at_rest);
  ASSERT_EQ(in.exit(), fmi2OK);
  EXPECT_EQ(in.get({acc})[0], pushed);
  ASSERT_EQ(in.step(0, h), fmi2OK);
  const double stepped = in.get({acc})[0];
  ASSERT_EQ(in.set({force}, {0.0}), fmi2OK);
  EXPECT_NE(in.get({acc})[0], stepped);
}

// A floor input ramping at a constant rate: what each step gives the occupant.
std::vector<double> occupant_run(master::instance& in, const master::fmu& f, double rate, int steps,
                                 double step) {
  const auto inputs = master::vrs_of(f, {"floor.acc_z"});
  const auto outputs = master::vrs_of(f, f.with_causality("output"));
  std::vector<double> out;
  for (int k = 0; k < steps; ++k) {
    EXPECT_EQ(in.set(inputs, {rate * k * step}), fmi2OK);
    EXPECT_EQ(in.set_derivatives(inputs, {rate}), fmi2OK);
    EXPECT_EQ(in.step(k * step, step), fmi2OK);
  }
  return in.get(outputs);
}

TEST(fmu_export, two_instances_are_independent_and_any_step_size_is_taken) {
  const auto& f = exported("occupant");
  master::instance a(f, "a"), b(f, "b"), alone(f, "alone");
  a.initialize();
  b.initialize();
  alone.initialize();
  // Interleaved: a and b each step with their own input.
  const auto inputs = master::vrs_of(f, {"floor.acc_z"});
  const auto outputs = master::vrs_of(f, f.with_causality("output"));
  for (int k = 0; k < 200; ++k) {
    ASSERT_EQ(a.set(inputs, {std::sin(0.05 * k)}), fmi2OK);
    ASSERT_EQ(b.set(inputs, {-3.0}), fmi2OK);
    ASSERT_EQ(a.step(k * h, h), fmi2OK);
    ASSERT_EQ(b.step(k * h, h), fmi2OK);
  }
  for (int k = 0; k < 200; ++k) {
    ASSERT_EQ(alone.set(inputs, {std::sin(0.05 * k)}), fmi2OK);
    ASSERT_EQ(alone.step(k * h, h), fmi2OK);
  }
  EXPECT_EQ(a.get(outputs), alone.get(outputs));
  EXPECT_NE(a.get(outputs), b.get(outputs));
  // A ramp is exact under the first-order hold at any step: 40 steps of 2.5 ms = 100 of 1 ms.
  master::instance coarse(f, "coarse"), fine(f, "fine");
  coarse.initialize();
  fine.initialize();
  const auto y_coarse = occupant_run(coarse, f, 50.0, 40, 2.5e-3);
  const auto y_fine = occupant_run(fine, f, 50.0, 100, 1e-3);
  for (std::size_t i = 0; i < y_fine.size(); ++i)
    EXPECT_NEAR(y_coarse[i], y_fine[i], 1e-9 * std::max(1.0, std::abs(y_fine[i]))) << i;
  EXPECT_NE(y_fine[0], 0.0);
}

TEST(fmu_export, bad_calls_answer_fmi2Error_with_a_logged_message) {
  const auto& f = exported("vehicle");
  const auto wheel = master::vrs_of(f, {"front_left.z"});
  const auto floor = master::vrs_of(f, {"row3.floor.acc_z"});
  {
    master::instance wrong(f, "wrong", "{not-this-guid}");
    EXPECT_EQ(wrong.c, nullptr);
    ASSERT_FALSE(wrong.log.empty());
    EXPECT_NE(wrong.log.back().find("guid"), std::string::npos);
  }
  master::instance in(f);
  ASSERT_NE(in.c, nullptr);
  auto expect_error = [&](fmi2Status s, const std::string& words) {
    EXPECT_EQ(s, fmi2Error);
    ASSERT_FALSE(in.log.empty());
    EXPECT_NE(in.log.back().find(words), std::string::npos) << in.log.back();
    in.log.clear();
  };
  expect_error(in.step(0, h), "not allowed in state 'instantiated'");
  expect_error(in.exit(), "not allowed");
  std::vector<double> v(1);
  expect_error(f.fn<fmi2GetRealTYPE>("fmi2GetReal")(in.c, floor.data(), 1, v.data()),
               "before initialization");
  in.initialize();
  expect_error(in.set(floor, {1.0}), "is an output");
  expect_error(in.set(wheel, {std::nan("")}), "not a finite number");
  expect_error(in.set({9999}, {1.0}), "value reference 9999");
  expect_error(in.step(0.5, h), "the FMU is at t = 0");
  expect_error(in.step(0, -h), "finite and positive");
  const fmi2Integer second[] = {2};
  const double dv[] = {1.0};
  expect_error(f.fn<fmi2SetRealInputDerivativesTYPE>("fmi2SetRealInputDerivatives")(
                   in.c, wheel.data(), 1, second, dv),
               "first order");
  // A rejected call leaves the FMU as it was: it steps on.
  EXPECT_EQ(in.step(0, h), fmi2OK);
  // The chain ends with its road.
  const auto& chain = exported("chain");
  master::instance c(chain, "chain");
  c.initialize();
  EXPECT_EQ(c.step(0, 1.0), fmi2Error);
  ASSERT_GE(c.log.size(), 1u);
  EXPECT_NE(c.log.back().find("--duration-s"), std::string::npos) << c.log.back();
  EXPECT_EQ(c.step(0, 2e-3), fmi2OK);
}

// The chain at h = 2.5 ms (not a multiple of its 1 ms step: subdivided at its grid, where it
// rates) against the chain at 1 ms, every 5 ms: the floor (the road linear between its samples,
// the vehicle's hold exact for it) to rounding; the occupants, fed the floor at the half-steps
// too, and their ratings close.
TEST(fmu_export, chain_takes_a_step_that_is_not_a_multiple_of_its_own) {
  const auto& f = exported("chain");
  const auto names = f.with_causality("output");
  const auto vrs = master::vrs_of(f, names);
  master::instance fine(f, "fine"), coarse(f, "coarse");
  fine.initialize();
  coarse.initialize();
  std::vector<double> peak(vrs.size(), 0.0), worst(vrs.size(), 0.0);
  for (int k = 0; k < 200; ++k) {
    ASSERT_EQ(fine.step(k * 1e-3, 1e-3), fmi2OK);
    const auto y = fine.get(vrs);
    for (std::size_t i = 0; i < y.size(); ++i) peak[i] = std::max(peak[i], std::abs(y[i]));
    if ((k + 1) % 5 != 0) continue;
    ASSERT_EQ(coarse.step((k - 4) * 1e-3, 2.5e-3), fmi2OK);
    ASSERT_EQ(coarse.step((k - 4) * 1e-3 + 2.5e-3, 2.5e-3), fmi2OK);
    const auto z = coarse.get(vrs);
    for (std::size_t i = 0; i < y.size(); ++i) worst[i] = std::max(worst[i], std::abs(z[i] - y[i]));
  }
  double floor = 0, rest = 0;
  for (std::size_t i = 0; i < vrs.size(); ++i) {
    const bool is_floor = names[i].find(".floor.") != std::string::npos;
    const double e = worst[i] / peak[i];
    EXPECT_LE(e, is_floor ? 1e-12 : 1e-3) << names[i];
    auto& bound = is_floor ? floor : rest;
    bound = std::max(bound, e);
  }
  std::printf("chain FMU at 2.5 ms against 1 ms, error / peak: floor %.3g, body and ratings %.3g\n",
              floor, rest);
}

// FMI 2.0 section 2.2.7 (table of causality × variability, initial), 2.2.8 (ModelStructure).
void validate(const master::fmu& f) {
  SCOPED_TRACE(f.identifier);
  const auto* root = f.description.FirstChildElement("fmiModelDescription");
  EXPECT_STREQ(root->Attribute("fmiVersion"), "2.0");
  EXPECT_EQ(std::string(root->Attribute("generationTool")).rfind("busride ", 0), 0u);
  const auto* cs = root->FirstChildElement("CoSimulation");
  for (const char* flag : {"canHandleVariableCommunicationStepSize", "canInterpolateInputs",
                           "canGetAndSetFMUstate", "canSerializeFMUstate"})
    EXPECT_TRUE(cs->BoolAttribute(flag)) << flag;
  EXPECT_STREQ(root->FirstChildElement("DefaultExperiment")->Attribute("stepSize"), "0.001");
  std::set<std::string> units;
  for (const auto* u = root->FirstChildElement("UnitDefinitions")->FirstChildElement("Unit"); u;
       u = u->NextSiblingElement("Unit"))
    EXPECT_TRUE(units.insert(u->Attribute("name")).second) << "unit declared twice";
  std::set<unsigned> vrs;
  std::set<std::string> names;
  std::vector<std::string> causality;
  for (const auto* sv =
           root->FirstChildElement("ModelVariables")->FirstChildElement("ScalarVariable");
       sv; sv = sv->NextSiblingElement("ScalarVariable")) {
    const std::string name = sv->Attribute("name");
    EXPECT_TRUE(names.insert(name).second) << name << " twice";
    EXPECT_TRUE(vrs.insert(sv->UnsignedAttribute("valueReference")).second) << name;
    const auto& v = f.variables.at(name);
    const auto* real = sv->FirstChildElement("Real");
    ASSERT_NE(real, nullptr) << name;
    EXPECT_TRUE(units.count(real->Attribute("unit"))) << name << ": undeclared unit";
    const bool start = real->Attribute("start") != nullptr;
    if (v.causality == "input") {
      EXPECT_TRUE(v.variability == "continuous" || v.variability == "discrete") << name;
      EXPECT_TRUE(v.initial.empty()) << name << ": an input has no initial";
      EXPECT_TRUE(start) << name << ": an input needs a start value";
    } else if (v.causality == "output") {
      EXPECT_NE(v.variability, "fixed") << name;
      EXPECT_NE(v.variability, "tunable") << name;
      EXPECT_TRUE(v.initial.empty() || v.initial == "calculated") << name;
      EXPECT_FALSE(start) << name << ": a calculated output has no start";
    } else {
      EXPECT_EQ(v.causality, "local") << name;
      if (v.variability == "constant") {
        EXPECT_EQ(v.initial, "exact") << name;
        EXPECT_TRUE(start) << name;
      }
    }
    causality.push_back(v.causality);
  }
  const auto* ms = root->FirstChildElement("ModelStructure");
  ASSERT_NE(ms, nullptr);
  EXPECT_EQ(ms->FirstChildElement("Derivatives"), nullptr);
  for (const char* section : {"Outputs", "InitialUnknowns"}) {
    std::set<unsigned> listed;
    const auto* list = ms->FirstChildElement(section);
    ASSERT_NE(list, nullptr) << section;
    unsigned previous = 0;
    for (const auto* u = list->FirstChildElement("Unknown"); u;
         u = u->NextSiblingElement("Unknown")) {
      const unsigned index = u->UnsignedAttribute("index");
      ASSERT_GE(index, 1u);
      ASSERT_LE(index, causality.size());
      EXPECT_GT(index, previous) << section << ": indices in ascending order";
      previous = index;
      EXPECT_EQ(causality[index - 1], "output") << section << " index " << index;
      listed.insert(index);
      ASSERT_NE(u->Attribute("dependencies"), nullptr);
      std::istringstream deps(u->Attribute("dependencies"));
      for (unsigned d; deps >> d;) {
        ASSERT_GE(d, 1u);
        ASSERT_LE(d, causality.size());
        EXPECT_EQ(causality[d - 1], "input")
            << section << " index " << index << " depends on " << d;
      }
    }
    // Every output is listed (for InitialUnknowns: every output, all of initial "calculated").
    EXPECT_EQ(listed.size(),
              static_cast<std::size_t>(std::count(causality.begin(), causality.end(), "output")))
        << section;
  }
}

TEST(fmu_export, model_descriptions_follow_the_fmi2_rules) {
  for (const char* kind : {"road", "vehicle", "occupant", "chain"}) validate(exported(kind));
  // The names of the issue.
  EXPECT_NO_THROW(exported("road").vr("rear_right.vel_z"));
  EXPECT_NO_THROW(exported("vehicle").vr("front_passenger.floor.acc_y"));
  EXPECT_NO_THROW(exported("chain").vr("row3.head.vdv"));
  EXPECT_NO_THROW(exported("occupant").vr("total_mass_kg"));
}

// The README's example master (docs/examples/fmu_master.c) on the chain FMU prints simulate's
// columns.
TEST(fmu_export, the_readme_example_master_runs_the_chain_fmu) {
  const auto& f = exported("chain");
  const auto& ref = reference();
  const std::vector<std::string> columns{"row3.head.acc_z", "front_passenger.floor.acc_x"};
  std::string command = std::string(BUSRIDE_FMU_EXAMPLE_MASTER) + " '" + f.dir.string() + "' " +
                        std::to_string(busride::common::to_seconds(test_scenario().duration_ns)) +
                        " 0.001";
  for (const auto& c : columns) {
    command += ' ';
    command += std::to_string(f.vr(c));
  }
  FILE* p = ::popen(command.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::size_t row = 0;
  char line[4096];
  while (std::fgets(line, sizeof line, p)) {
    double t = 0, a = 0, b = 0;
    ASSERT_EQ(std::sscanf(line, "%lf,%lf,%lf", &t, &a, &b), 3) << line;
    ASSERT_LT(row, ref.rows());
    EXPECT_EQ(a, ref.at(row, static_cast<std::size_t>(ref.column_index(columns[0])))) << row;
    EXPECT_EQ(b, ref.at(row, static_cast<std::size_t>(ref.column_index(columns[1])))) << row;
    ++row;
  }
  EXPECT_EQ(::pclose(p), 0);
  EXPECT_EQ(row, ref.rows());
}

// Runs a shell command; returns its exit status and what it printed.
std::pair<int, std::string> shell(const std::string& command) {
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  std::string out;
  char buf[512];
  while (p && std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = p ? ::pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

TEST(fmu_export, the_command_writes_an_fmu_and_names_bad_input) {
  const std::string busride = BUSRIDE_BINARY_DIR "/orchestrator/busride";
  const auto file = work() / "cli-vehicle.fmu";
  const auto [ok, said] = shell(
      busride + " export-fmu vehicle --seats row3 --duration-s 0.1 --out '" + file.string() + "'");
  ASSERT_EQ(ok, 0) << said;
  EXPECT_NE(said.find("busride_vehicle, 8 inputs, 5 outputs"), std::string::npos) << said;
  const master::fmu f(file, work() / "cli-vehicle");
  EXPECT_NO_THROW(f.vr("row3.floor.acc_z"));
  master::instance in(f);
  in.initialize();
  EXPECT_EQ(in.step(0, 0.05), fmi2OK);
  const auto [bad_kind, why] = shell(busride + " export-fmu wheel --out x.fmu");
  EXPECT_EQ(bad_kind, 2);
  EXPECT_NE(why.find("unknown kind 'wheel'"), std::string::npos) << why;
  const auto [bad_seat, seat_why] = shell(busride + " export-fmu chain --seats nowhere --out '" +
                                          (work() / "x.fmu").string() + "'");
  EXPECT_EQ(bad_seat, 2);
  EXPECT_NE(seat_why.find("unknown seat 'nowhere'"), std::string::npos) << seat_why;
  EXPECT_FALSE(fs::exists(work() / "x.fmu"));
}

TEST(fmu_export, the_library_needs_no_protobuf_dds_or_busride_library) {
  const auto lib = exported("chain").dir / "binaries" / "linux64" / "busride_chain.so";
  FILE* p = ::popen(("readelf -d '" + lib.string() + "' 2>&1").c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ASSERT_EQ(::pclose(p), 0) << "readelf: " << out;
  ASSERT_NE(out.find("NEEDED"), std::string::npos) << out;
  for (const char* banned :
       {"protobuf", "dds", "busride", "sundials", "spdlog", "fmt", "zip", "tinyxml"})
    EXPECT_EQ(out.find(banned), std::string::npos) << banned << " in\n" << out;
}

}  // namespace
