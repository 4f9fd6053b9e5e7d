// The encoded form of a distributed run's setup and its layout of processes and endpoints.
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "busride/common/error.hpp"
#include "busride/scenario/run_setup.hpp"
#include "busride/scenario/scenario_config.hpp"
#include "busride/stage/stage.hpp"
#include "run_setup.pb.h"

namespace busride::common {
namespace {

int outputs_of(const distributed_setup& d, const std::string& topic) {
  return static_cast<int>(std::count_if(d.outputs.begin(), d.outputs.end(),
                                        [&](const output_spec& o) { return o.topic == topic; }));
}

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ",") + s;
  return out;
}

}  // namespace

namespace {
std::vector<component_spec> components_of_separate(const distributed_setup& d);
}  // namespace

std::string encode_run_setup(const distributed_setup& d) {
  config::RunSetup m;
  *m.mutable_scenario() = to_config(d.s);
  m.set_grant_window(d.grant_window);
  m.set_timeseries(d.timeseries);
  for (const auto& [seat, csv] : d.sensor_csv) (*m.mutable_sensor_csv())[seat] = csv;
  m.set_sensor_column(d.sensor_column);
  for (const auto& l : d.sensors) {
    auto& out = *m.add_sensors();
    out.set_kind(l.kind);
    out.set_target(l.target);
    out.set_source(l.source);
    out.set_column(l.column);
    out.set_beside_model(l.beside_model);
    for (const auto& [point, column] : l.channels) (*out.mutable_channels())[point] = column;
    for (const auto& [point, deg] : l.tilt_deg) (*out.mutable_tilt_deg())[point] = deg;
  }
  for (const auto& o : d.outputs) {
    auto& out = *m.add_outputs();
    out.set_topic(o.topic);
    out.set_seat(o.seat);
    out.set_sink(o.sink);
  }
  const auto& r = d.realtime;
  auto& rt = *m.mutable_realtime();
  rt.set_factor(r.factor);
  rt.set_hard(r.hard);
  rt.set_tolerance_ns(r.tolerance_ns);
  rt.set_late(r.late == late_input::hold   ? config::LATE_INPUT_HOLD
              : r.late == late_input::fail ? config::LATE_INPUT_FAIL
                                           : config::LATE_INPUT_WAIT);
  rt.set_input_timeout_ns(r.input_timeout_ns);
  rt.set_max_garbled(r.max_garbled);
  rt.set_input_margin_ns(r.input_margin_ns);
  rt.set_rt_priority(r.rt_priority);
  rt.set_spin_ns(r.spin_ns);
  rt.set_cpu_latency_us(r.cpu_latency_us);
  for (const auto& c : d.contacts) {
    auto& out = *m.add_contacts();
    out.set_name(c.name);
    out.set_x_m(c.x_m);
    out.set_y_m(c.y_m);
  }
  for (const auto& p : d.body_points) m.add_body_points(p);
  m.set_coupled_mass_kg(d.coupled_mass_kg);
  m.set_seat_travel_limit_m(d.seat_travel_limit_m);
  for (const auto& g : d.colocate) m.add_colocate(g);
  std::string text;
  if (!google::protobuf::TextFormat::PrintToString(m, &text))
    throw std::runtime_error("encode_run_setup: the run setup does not print as text format");
  return text;
}

namespace {

// Collects the text-format parser's first error with its place (1-based line:column) and the
// field named at the start of that line.
class first_error : public google::protobuf::io::ErrorCollector {
 public:
  explicit first_error(const std::string& text) : text_(text) {}
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (!message_.empty()) return;
    place_ = std::to_string(line + 1) + ":" + std::to_string(column + 1);
    message_ = message;
    std::istringstream in(text_);
    std::string l;
    for (int i = 0; i <= line && std::getline(in, l);) ++i;
    const auto from = l.find_first_not_of(" \t");
    if (from == std::string::npos) return;
    const auto to = l.find_first_not_of(
        "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_", from);
    field_ = l.substr(from, (to == std::string::npos ? l.size() : to) - from);
  }
  std::string place_, message_, field_;

 private:
  const std::string& text_;
};

}  // namespace

distributed_setup decode_run_setup(const std::string& text, const std::string& where) {
  config::RunSetup m;
  google::protobuf::TextFormat::Parser parser;
  first_error errors(text);
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(text, &m))
    throw input_error(
        where + ":" + errors.place_ + (errors.field_.empty() ? "" : " field " + errors.field_),
        errors.message_.empty() ? "not a valid busride.config.RunSetup" : errors.message_);
  // Every field is taken from the message (its zero when absent), not from the struct defaults.
  distributed_setup d;
  d.s = scenario_fields(m.scenario());
  d.grant_window = m.grant_window();
  d.timeseries = m.timeseries();
  d.sensor_csv.insert(m.sensor_csv().begin(), m.sensor_csv().end());
  d.sensor_column = m.sensor_column();
  for (const auto& in : m.sensors()) {
    sensor_spec l;
    l.kind = in.kind();
    l.target = in.target();
    l.source = in.source();
    l.column = in.column();
    l.beside_model = in.beside_model();
    l.channels.insert(in.channels().begin(), in.channels().end());
    l.tilt_deg.insert(in.tilt_deg().begin(), in.tilt_deg().end());
    d.sensors.push_back(std::move(l));
  }
  for (const auto& in : m.outputs()) d.outputs.push_back({in.topic(), in.seat(), in.sink()});
  const auto& rt = m.realtime();
  auto& r = d.realtime;
  r.factor = rt.factor();
  r.hard = rt.hard();
  r.tolerance_ns = rt.tolerance_ns();
  r.late = rt.late() == config::LATE_INPUT_HOLD   ? late_input::hold
           : rt.late() == config::LATE_INPUT_FAIL ? late_input::fail
                                                  : late_input::wait;
  r.input_timeout_ns = rt.input_timeout_ns();
  r.max_garbled = rt.max_garbled();
  r.input_margin_ns = rt.input_margin_ns();
  r.rt_priority = rt.rt_priority();
  r.spin_ns = rt.spin_ns();
  r.cpu_latency_us = rt.cpu_latency_us();
  for (const auto& c : m.contacts()) d.contacts.push_back({c.name(), c.x_m(), c.y_m()});
  d.body_points.assign(m.body_points().begin(), m.body_points().end());
  d.coupled_mass_kg = m.coupled_mass_kg();
  d.seat_travel_limit_m = m.seat_travel_limit_m();
  if (!std::isfinite(d.seat_travel_limit_m) || d.seat_travel_limit_m < 0)
    throw input_error(where + " field seat_travel_limit_m",
                      "the seat travel limit must be finite and >= 0");
  for (const auto& g : m.colocate()) d.colocate.push_back(colocation_group(g, where + " colocate"));
  // The orchestrator ships what it read from the models: without them a component would run
  // on no contacts or no points.
  if (d.contacts.empty())
    throw input_error(where + " field contacts", "no tyre contacts of the vehicle");
  if (d.body_points.empty())
    throw input_error(where + " field body_points", "no point names of the occupant model");
  validate(d);
  return d;
}

void validate(const distributed_setup& d) {
  common::validate(d.s);
  if (d.grant_window < 1)
    throw input_error("--grant-window",
                      "must be at least 1, got " + std::to_string(d.grant_window));
  for (const auto& [seat, csv] : d.sensor_csv) {
    if (std::find(d.s.seats.begin(), d.s.seats.end(), seat) == d.s.seats.end())
      throw input_error("--floor-seat",
                        "seat '" + seat + "' is not among --seats " + join(d.s.seats));
    if (d.s.coupling_mode == coupling::two_way)
      throw input_error("--floor-from-csv",
                        "a recorded floor cannot take the seat force back: use "
                        "--coupling one-way with a floor sensor");
  }
  std::vector<std::string> ids;
  for (const auto& l : d.sensors) {
    const std::string option = l.option();
    if (l.kind != "floor" && l.kind != "body" && l.kind != "road")
      throw input_error(option, "KIND must be road, floor or body, got '" + l.kind + "'");
    if (l.kind == "road") {
      if (l.target != "both" && l.target != "left" && l.target != "right")
        throw input_error(option,
                          "a road sensor's TARGET is both, left or right, got '" + l.target + "'");
      if (std::any_of(ids.begin(), ids.end(),
                      [](const std::string& id) { return id.rfind("sensor-road-", 0) == 0; }))
        throw input_error(option, "a second road sensor: one stands in for the road");
      ids.push_back(l.id());
      continue;  // the vehicle still takes the seat forces: two-way coupling works
    }
    if (std::find(d.s.seats.begin(), d.s.seats.end(), l.target) == d.s.seats.end())
      throw input_error(option, "seat '" + l.target + "' is not among --seats " + join(d.s.seats));
    if (std::find(ids.begin(), ids.end(), l.id()) != ids.end() ||
        (l.kind == "floor" && d.sensor_csv.count(l.target)))
      throw input_error(option, "a second " + l.kind + " sensor for seat '" + l.target + "'");
    ids.push_back(l.id());
    for (const auto& [point, deg] : l.tilt_deg)
      if (!(std::abs(deg) < 80))
        throw input_error("--body-tilt-deg " + point,
                          "a tilt must lie within ±80° of the vertical, got " + exact(deg));
    if (l.beside_model && l.kind != "body")
      throw input_error(option, "only a body sensor runs beside a model (--side-by-side)");
    if (d.s.coupling_mode == coupling::two_way)
      throw input_error(option, "a measured " + l.kind +
                                    " cannot take the seat force back: use --coupling one-way");
  }
  std::vector<std::string> output_ids;
  for (const auto& o : d.outputs) {
    if (o.topic != "floor" && o.topic != "body" && o.topic != "road")
      throw input_error(o.option(), "TOPIC must be road, floor or body, got '" + o.topic + "'");
    if (o.topic == "road") {
      if (o.seat != "both")
        throw input_error(o.option(), "the road's SEAT is 'both' (both tracks are written)");
    } else if (std::find(d.s.seats.begin(), d.s.seats.end(), o.seat) == d.s.seats.end())
      throw input_error(o.option(),
                        "seat '" + o.seat + "' is not among --seats " + join(d.s.seats));
    if (std::find(output_ids.begin(), output_ids.end(), o.id()) != output_ids.end())
      throw input_error(o.option(), "the same topic and seat twice");
    output_ids.push_back(o.id());
  }
  std::vector<std::string> grouped;
  std::vector<std::string> present;
  for (const auto& c : components_of_separate(d)) present.push_back(c.kind);
  for (const auto& g : d.colocate)
    for (const auto& kind : kinds_of(g)) {
      if (std::find(grouped.begin(), grouped.end(), kind) != grouped.end())
        throw input_error("--colocate " + g, "the " + kind + " is in two groups");
      if (std::find(present.begin(), present.end(), kind) == present.end())
        throw input_error("--colocate " + g, "this run has no " + kind +
                                                 " process (a sensor stands in for it, or "
                                                 "nothing needs it)");
      grouped.push_back(kind);
    }
  const auto& r = d.realtime;
  if (!(r.factor >= 0) || !std::isfinite(r.factor))
    throw input_error("--realtime", "factor must be a positive number, got " + exact(r.factor));
  if (r.tolerance_ns < 0) throw input_error("--deadline-tolerance-ms", "must not be negative");
  if (r.input_timeout_ns <= 0) throw input_error("--input-timeout-s", "must be positive");
}

const char* to_string(late_input l) {
  switch (l) {
    case late_input::hold:
      return "hold";
    case late_input::fail:
      return "fail";
    default:
      return "wait";
  }
}

late_input parse_late_input(const std::string& text) {
  if (text == "wait") return late_input::wait;
  if (text == "hold") return late_input::hold;
  if (text == "fail") return late_input::fail;
  throw input_error("--late-input", "expected wait, hold or fail, got '" + text + "'");
}

bool floor_from_sensor(const distributed_setup& d, const std::string& seat) {
  return d.sensor_csv.count(seat) > 0 ||
         std::any_of(d.sensors.begin(), d.sensors.end(),
                     [&](const sensor_spec& l) { return l.kind == "floor" && l.target == seat; });
}

bool body_from_sensor(const distributed_setup& d, const std::string& seat) {
  return std::any_of(d.sensors.begin(), d.sensors.end(), [&](const sensor_spec& l) {
    return l.kind == "body" && !l.beside_model && l.target == seat;
  });
}

std::vector<std::string> measured_seats(const distributed_setup& d) {
  std::vector<std::string> out;
  for (const auto& seat : d.s.seats)
    for (const auto& l : d.sensors)
      if (l.kind == "body" && l.beside_model && l.target == seat) out.push_back(seat);
  return out;
}

std::vector<std::string> occupant_seats(const distributed_setup& d) {
  std::vector<std::string> out;
  for (const auto& seat : d.s.seats)
    if (!body_from_sensor(d, seat)) out.push_back(seat);
  return out;
}

const output_spec* find_output(const distributed_setup& d, const std::string& id) {
  for (const auto& o : d.outputs)
    if (o.id() == id) return &o;
  return nullptr;
}

const sensor_spec* find_sensor(const distributed_setup& d, const std::string& id) {
  for (const auto& l : d.sensors)
    if (l.id() == id) return &l;
  return nullptr;
}

namespace {
// The road and vehicle feed the occupant model, the floor columns of the time series and floor
// sinks: with a body sensor at every seat, no series and no floor sink, nobody needs them.
bool vehicle_runs(const distributed_setup& d) {
  return !occupant_seats(d).empty() || d.timeseries || outputs_of(d, "floor") > 0;
}
}  // namespace

std::vector<std::string> floor_rated_seats(const distributed_setup& d) {
  // The evaluator rates the vehicle model's floor beside the occupant model's body: a seat
  // qualifies where both models run.
  std::vector<std::string> out;
  for (const auto& seat : occupant_seats(d))
    if (!floor_from_sensor(d, seat)) out.push_back(seat);
  return out;
}

namespace {
std::vector<component_spec> components_of_separate(const distributed_setup& d) {
  const bool modelled = !occupant_seats(d).empty();
  std::vector<component_spec> out;
  if (vehicle_runs(d)) {
    const bool measured_road = std::any_of(d.sensors.begin(), d.sensors.end(),
                                           [](const sensor_spec& l) { return l.kind == "road"; });
    if (!measured_road) out.push_back({"road", "road", ""});
    out.push_back({"vehicle", "vehicle", ""});
  }
  if (modelled) out.push_back({"occupant", "occupant", ""});
  for (const auto& [seat, csv] : d.sensor_csv) out.push_back({"sensor-" + seat, "sensor", seat});
  for (const auto& l : d.sensors) out.push_back({l.id(), "sensor", l.target});
  for (const auto& o : d.outputs) out.push_back({o.id(), "sink", o.seat});
  out.push_back({"evaluator", "evaluator", ""});
  return out;
}
}  // namespace

std::vector<component_spec> components_of(const distributed_setup& d) {
  std::vector<component_spec> out;
  for (auto& c : components_of_separate(d)) {
    const auto process = process_of(d, c.kind);
    if (process == c.kind || c.kind == "sensor" || c.kind == "sink") {
      out.push_back(std::move(c));
      continue;
    }
    // A group takes the place of its first stage.
    if (std::none_of(out.begin(), out.end(),
                     [&](const component_spec& o) { return o.id == process; }))
      out.push_back({process, process, ""});
  }
  return out;
}

const std::vector<std::string>& stage_kinds() {
  static const std::vector<std::string> kinds{"road", "vehicle", "occupant", "evaluator"};
  return kinds;
}

std::vector<std::string> kinds_of(const std::string& process) {
  std::vector<std::string> out;
  std::size_t from = 0;
  for (;;) {
    const auto at = process.find('+', from);
    out.push_back(process.substr(from, at == std::string::npos ? at : at - from));
    if (at == std::string::npos) return out;
    from = at + 1;
  }
}

std::string colocation_group(const std::string& kinds, const std::string& option) {
  std::vector<std::string> given;
  std::string list = kinds;
  std::replace(list.begin(), list.end(), ',', '+');
  for (const auto& k : kinds_of(list)) {
    if (std::find(stage_kinds().begin(), stage_kinds().end(), k) == stage_kinds().end())
      throw input_error(option, "'" + k +
                                    "' is not a stage kind (road, vehicle, occupant, "
                                    "evaluator; sensors and sinks stay processes of their own)");
    if (std::find(given.begin(), given.end(), k) != given.end())
      throw input_error(option, "the " + k + " is named twice");
    given.push_back(k);
  }
  if (given.size() < 2) throw input_error(option, "a group co-locates at least two kinds");
  // One process steps its stages together: a stage outside between two of them would wait for
  // the process, which waits for it.
  std::string group;
  std::size_t first = stage_kinds().size(), last = 0;
  for (std::size_t i = 0; i < stage_kinds().size(); ++i)
    if (std::find(given.begin(), given.end(), stage_kinds()[i]) != given.end()) {
      group += (group.empty() ? "" : "+") + stage_kinds()[i];
      first = std::min(first, i);
      last = i;
    }
  for (std::size_t i = first; i <= last; ++i) {
    const auto& between = stage_kinds()[i];
    if (std::find(given.begin(), given.end(), between) == given.end())
      throw input_error(option,
                        "co-located stages must follow one another in the chain road → "
                        "vehicle → occupant → evaluator: the " +
                            between + " between them would wait for this process, and it for the " +
                            between);
  }
  return group;
}

std::string process_of(const distributed_setup& d, const std::string& kind) {
  for (const auto& g : d.colocate) {
    const auto kinds = kinds_of(g);
    if (std::find(kinds.begin(), kinds.end(), kind) != kinds.end()) return g;
  }
  return kind;
}

bool internal_input(const distributed_setup& d, const std::string& consumer,
                    const std::string& topic, const std::string& seat) {
  const std::string producer = topic == stage::topic::wheel_input     ? "road"
                               : topic == stage::topic::floor_motion  ? "vehicle"
                               : topic == stage::topic::body_response ? "occupant"
                               : topic == stage::topic::seat_force    ? "occupant"
                                                                      : "";
  if (producer.empty() || consumer == producer) return false;
  const auto process = process_of(d, consumer);
  if (process == consumer || process != process_of(d, producer)) return false;
  // A sensor in the producer's place at this seat: its samples come over DDS. (A co-located
  // road exists only without a road sensor; two-way coupling has no sensor seats.)
  if (topic == stage::topic::floor_motion) return !floor_from_sensor(d, seat);
  if (topic == stage::topic::body_response) return !body_from_sensor(d, seat);
  return true;
}

bool floor_relayed(const distributed_setup& d) {
  const auto evaluator = process_of(d, "evaluator");
  return !floor_rated_seats(d).empty() && evaluator != process_of(d, "vehicle") &&
         evaluator != process_of(d, "occupant");
}

namespace {
// Whether `consumer` runs and reads `topic` over DDS: some item of its input is not handed over
// by a stage beside it.
bool reads_over_dds(const distributed_setup& d, const std::string& consumer,
                    const std::string& topic, const std::vector<std::string>& seats) {
  return std::any_of(seats.begin(), seats.end(), [&](const std::string& seat) {
    return !internal_input(d, consumer, topic, seat);
  });
}
// Counts a participant of `process` unless it is `own` (the writer's or reader's own process:
// what is handed over there travels no topic).
int other(const distributed_setup& d, const std::string& kind, const std::string& own) {
  return process_of(d, kind) == own ? 0 : 1;
}
}  // namespace

int expected_wheel_readers(const distributed_setup& d, const std::string& own) {
  return (reads_over_dds(d, "vehicle", std::string(stage::topic::wheel_input), {""})
              ? other(d, "vehicle", own)
              : 0) +
         outputs_of(d, "road");
}
int expected_floor_readers(const distributed_setup& d, const std::string& own) {
  const auto modelled = occupant_seats(d);
  const auto rated = floor_rated_seats(d);
  const bool occupant =
      !modelled.empty() &&
      reads_over_dds(d, "occupant", std::string(stage::topic::floor_motion), modelled);
  const bool evaluator =
      !rated.empty() && !floor_relayed(d) &&
      reads_over_dds(d, "evaluator", std::string(stage::topic::floor_motion), rated);
  return (occupant ? other(d, "occupant", own) : 0) + (evaluator ? other(d, "evaluator", own) : 0) +
         (d.timeseries ? 1 : 0) + outputs_of(d, "floor");
}
int expected_body_readers(const distributed_setup& d, const std::string& own) {
  return (reads_over_dds(d, "evaluator", std::string(stage::topic::body_response), d.s.seats)
              ? other(d, "evaluator", own)
              : 0) +
         (d.timeseries ? 1 : 0) + outputs_of(d, "body");
}
int expected_force_readers(const distributed_setup& d, const std::string& own) {
  return reads_over_dds(d, "vehicle", std::string(stage::topic::seat_force), d.s.seats)
             ? other(d, "vehicle", own)
             : 0;
}
int expected_floor_writers(const distributed_setup& d, const std::string& own) {
  return other(d, "vehicle", own) + static_cast<int>(d.sensor_csv.size()) +
         static_cast<int>(std::count_if(d.sensors.begin(), d.sensors.end(),
                                        [](const sensor_spec& l) { return l.kind == "floor"; }));
}
int expected_body_writers(const distributed_setup& d, const std::string& own) {
  return (occupant_seats(d).empty() ? 0 : other(d, "occupant", own)) +
         static_cast<int>(std::count_if(
             d.sensors.begin(), d.sensors.end(),
             [](const sensor_spec& l) { return l.kind == "body" && !l.beside_model; }));
}

}  // namespace busride::common
