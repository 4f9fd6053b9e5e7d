#include <google/protobuf/descriptor.h>
#include <google/protobuf/text_format.h>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/evaluator/weighting.hpp"
#include "busride/farm/scenario_text.hpp"
#include "busride/farm/study.hpp"
#include "busride/occupant/occupant_model.hpp"
#include "busride/road/road.hpp"
#include "busride/vehicle/vehicle_model.hpp"

namespace busride::orchestration {
namespace fs = std::filesystem;
namespace pb = google::protobuf;

namespace {

// One step of a field path from the Study root: field name and index (-1 for a singular field).
struct step {
  const char* field;
  int index = -1;
};

// Turns a field path into "file:line:col" using the text-format parse tree, so validation
// errors found after parsing still point at the offending line.
class locator {
 public:
  locator(std::string file, const std::string& text) : file_(std::move(file)), text_(text) {
    if (text.empty()) return;
    config::Study scratch;
    pb::TextFormat::Parser parser;
    parser.WriteLocationsTo(&tree_);
    have_tree_ = parser.ParseFromString(text, &scratch);
  }

  // Location of the deepest element of `path` that the file spells out (a missing field is
  // reported at its enclosing message).
  std::pair<int, int> line_col(std::initializer_list<step> path) const {
    if (!have_tree_) return {0, 0};
    const pb::Descriptor* type = config::Study::descriptor();
    const pb::TextFormat::ParseInfoTree* tree = &tree_;
    std::pair<int, int> best{1, 1};
    int enclosing_end = 1 << 30;  // last line of the enclosing message
    for (const auto& s : path) {
      const pb::FieldDescriptor* field = type ? type->FindFieldByName(s.field) : nullptr;
      if (!field || !tree) break;
      const int index = field->is_repeated() ? std::max(0, s.index) : -1;
      const auto range = tree->GetLocationRange(field, index);
      if (range.start.line < 0) {
        // Elements of a scalar list `f: [a, b]` carry no location of their own, and a missing
        // field none at all: the field's name inside the enclosing message, else the message.
        for (int k = 0;; ++k) {
          const auto [line, col] = common::find_field_location(text_, s.field, k);
          if (line == 0 || line > enclosing_end) break;
          if (line >= best.first) {
            best = {line, col};
            break;
          }
        }
        break;
      }
      best = {range.start.line + 1, range.start.column + 1};
      if (field->type() != pb::FieldDescriptor::TYPE_MESSAGE) break;
      enclosing_end = range.end.line + 1;
      tree = tree->GetTreeForNested(field, index);
      type = field->message_type();
    }
    return best;
  }

  std::string at(std::initializer_list<step> path) const {
    const auto [line, col] = line_col(path);
    return common::location(file_, line, col);
  }

  // For validate_road: the `occurrence`-th `field` at or after `from_line`.
  std::string field_after(const std::string& field, int occurrence, int from_line) const {
    if (text_.empty()) return file_ + " field " + field;
    int seen = 0;
    for (int k = 0;; ++k) {
      const auto [line, col] = common::find_field_location(text_, field, k);
      if (line == 0) break;
      if (line < from_line) continue;
      if (seen++ == occurrence) return common::location(file_, line, col);
    }
    return common::location(file_, from_line, 0);
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  const std::string& text_;
  pb::TextFormat::ParseInfoTree tree_;
  bool have_tree_ = false;
};

[[noreturn]] void fail(const std::string& where, const std::string& field,
                       const std::string& what) {
  throw common::input_error(where, "field " + field + ": " + what);
}

bool valid_name(const std::string& name, bool allow_dot) {
  if (name.empty()) return false;
  return std::all_of(name.begin(), name.end(), [&](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ||
           (allow_dot && c == '.');
  });
}

bool looks_like_path(const std::string& s) {
  return s.find('/') != std::string::npos || s.ends_with(".textproto") || s.ends_with(".json") ||
         s.ends_with(".pbtxt");
}

std::string known_presets(const std::string& kind) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(vehicle::config_dir()) / kind, ec))
    if (e.path().extension() == ".textproto") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// A preset name (configs/<kind>/<name>.textproto) or a path relative to the study's folder.
fs::path resolve_preset(const std::string& value, const std::string& kind, const fs::path& base,
                        const std::string& where, const std::string& field) {
  if (looks_like_path(value)) {
    fs::path p(value);
    if (p.is_relative() && !base.empty() && fs::exists(base / p)) p = base / p;
    if (!fs::exists(p)) fail(where, field, "file '" + value + "' does not exist");
    return p;
  }
  const fs::path p = fs::path(vehicle::config_dir()) / kind / (value + ".textproto");
  if (!fs::exists(p))
    fail(where, field,
         "unknown " + kind.substr(0, kind.size() - 1) + " preset '" + value +
             "' (known: " + known_presets(kind) + ")");
  return p;
}

std::string format_speed(double v) {
  return fmt::format("{:g}", v);
}

// Models shared by the cells of one sweep: loaded once per (vehicle, layout, occupant).
struct sweep_models {
  std::vector<vehicle::seat_mount> layout;
  std::vector<std::string> points;  // the occupant's points
};

// What the model loaders take: the preset name itself, or the resolved path.
std::string preset_argument(const std::string& value, const std::string& kind, const fs::path& base,
                            const std::string& where, const std::string& field) {
  const auto path = resolve_preset(value, kind, base, where, field);
  return looks_like_path(value) ? path.string() : value;
}

sweep_models load_models(const std::string& vehicle_name, const std::string& layout_name,
                         const std::string& occupant_name,
                         const std::function<std::string(const char*)>& at, const fs::path& dir,
                         const std::string& prefix) {
  sweep_models m;
  std::optional<vehicle::vehicle_model> vehicle;
  const auto vehicle_arg =
      preset_argument(vehicle_name, "vehicles", dir, at("vehicle"), prefix + "vehicle");
  try {
    vehicle.emplace(vehicle::vehicle_model::load(vehicle_arg));
  } catch (const std::exception& e) {
    fail(at("vehicle"), prefix + "vehicle", e.what());
  }
  const auto layout_arg =
      preset_argument(layout_name, "seats", dir, at("seat_layout"), prefix + "seat_layout");
  try {
    m.layout = vehicle::load_seat_layout(layout_arg, *vehicle);
  } catch (const std::exception& e) {
    fail(at("seat_layout"), prefix + "seat_layout", e.what());
  }
  const auto occupant_arg =
      preset_argument(occupant_name, "occupants", dir, at("occupant"), prefix + "occupant");
  try {
    const auto model = occupant::load_occupant_model(occupant_arg);
    for (const auto& p : model->point_names()) m.points.push_back(p);
  } catch (const std::exception& e) {
    fail(at("occupant"), prefix + "occupant", e.what());
  }
  return m;
}

void check_seats(const std::vector<std::string>& seats, const sweep_models& models,
                 const std::function<std::string(int)>& where, const std::string& field) {
  for (std::size_t i = 0; i < seats.size(); ++i) {
    const auto& id = seats[i];
    const bool known = std::any_of(models.layout.begin(), models.layout.end(),
                                   [&](const auto& m) { return m.id == id; });
    if (!known)
      fail(where(static_cast<int>(i)), field,
           "unknown seat '" + id + "' (the layout has " + std::to_string(models.layout.size()) +
               " seats, e.g. " + models.layout.front().id + "; or use \"all\")");
  }
}

// Where a field of one element of a repeated Study field is: sweeps[i].rate_hz, ...
struct element_at {
  const locator& loc;
  const char* list;
  int i;
  std::string operator()(const char* field, int index = -1) const {
    return loc.at({{list, i}, {field, index}});
  }
};

// What the parts of study_from_config share.
struct study_context {
  const config::Study& c;
  const locator& loc;
  const fs::path& dir;         // the study's folder, for relative presets
  std::set<std::string>& ids;  // scenario ids so far
  study& out;
};

// A sweep's settings that every one of its cells shares, checked.
struct sweep_plan {
  std::string f;  // "sweeps[i]." for messages
  std::string name;
  common::time_ns step_ns = 0;
  double duration_s = 0;  // the sweep's; a road may give its own
  std::string vehicle, layout, occupant;
  std::vector<std::string> seats, points;
  std::map<std::string, std::string> point_labels;  // model point -> the study's name
  double timeseries_speed_kmh = 0;
};

std::string sweep_name(const config::Sweep& sw, int si, const element_at& at, const std::string& f,
                       std::set<std::string>& sweep_names) {
  const std::string name = sw.name().empty() ? "sweep" + std::to_string(si + 1) : sw.name();
  if (!valid_name(name, false))
    fail(at("name"), f + "name", "'" + name + "' must be [A-Za-z0-9_-]+");
  if (!sweep_names.insert(name).second)
    fail(at("name"), f + "name", "duplicate sweep name '" + name + "'");
  return name;
}

void check_sweep_lists(const config::Sweep& sw, const element_at& at, const std::string& f) {
  if (sw.roads().empty()) fail(at("roads"), f + "roads", "empty sweep: no roads");
  if (sw.speeds_kmh().empty()) fail(at("speeds_kmh"), f + "speeds_kmh", "empty sweep: no speeds");
  if (sw.seats().empty()) fail(at("seats"), f + "seats", "empty sweep: no seats");
  for (int i = 0; i < sw.speeds_kmh_size(); ++i) {
    const double v = sw.speeds_kmh(i);
    if (!std::isfinite(v) || v <= 0.0)
      fail(at("speeds_kmh", i), f + "speeds_kmh",
           fmt::format("speed must be a positive finite number of km/h, got {}", v));
    if (v > 200.0)
      fail(at("speeds_kmh", i), f + "speeds_kmh", fmt::format("{} km/h is beyond any coach", v));
  }
}

common::time_ns sweep_step_ns(const config::Sweep& sw, const element_at& at, const std::string& f) {
  double rate = sw.rate_hz() == 0.0 ? 1000.0 : sw.rate_hz();
  common::time_ns step_ns = 0;
  if (!std::isfinite(rate))
    fail(at("rate_hz"), f + "rate_hz", fmt::format("must be a finite rate in Hz, got {}", rate));
  if (rate < evaluator::min_sample_rate_hz)
    fail(
        at("rate_hz"), f + "rate_hz",
        fmt::format("{} Hz is below 250 Hz, the lowest rate the ISO 2631-1 filters support", rate));
  if (rate > evaluator::max_sample_rate_hz)
    fail(at("rate_hz"), f + "rate_hz",
         fmt::format("{} Hz is above 10 kHz, the highest rate the ISO 2631-1 filters support",
                     rate));
  try {
    step_ns = common::step_from_rate_hz(rate);
  } catch (const std::invalid_argument& e) {
    fail(at("rate_hz"), f + "rate_hz", e.what());
  }
  return step_ns;
}

common::time_ns check_duration(double d, const std::string& where_d, const std::string& field,
                               common::time_ns step_ns) {
  if (!std::isfinite(d) || d < 0.0)
    fail(where_d, field, fmt::format("duration must be finite and positive, got {} s", d));
  const auto ns = common::seconds_to_ns(d);
  if (ns < step_ns)
    fail(where_d, field,
         fmt::format("duration {} s is shorter than one step ({} s)", d,
                     common::to_seconds(step_ns)));
  return ns;
}

std::vector<std::string> sweep_seats(const config::Sweep& sw, const sweep_models& models,
                                     const element_at& at, const std::string& f) {
  std::vector<std::string> seats;
  if (sw.seats_size() == 1 && sw.seats(0) == "all") {
    for (const auto& m : models.layout) seats.push_back(m.id);
  } else {
    seats.assign(sw.seats().begin(), sw.seats().end());
    check_seats(
        seats, models, [&](int i) { return at("seats", i); }, f + "seats");
    std::set<std::string> unique(seats.begin(), seats.end());
    if (unique.size() != seats.size()) fail(at("seats"), f + "seats", "a seat is listed twice");
  }
  return seats;
}

// The sweep's points (model points; the study's names for them in point_labels).
void read_points(const config::Sweep& sw, const sweep_models& models, const element_at& at,
                 sweep_plan& plan) {
  const std::string& f = plan.f;
  const std::string& occupant_name = plan.occupant;
  auto is_model_point = [&](const std::string& p) {
    return std::find(models.points.begin(), models.points.end(), p) != models.points.end();
  };
  // The study's names for model points: study name → model point.
  std::map<std::string, std::string> named;
  for (int i = 0; i < sw.point_names_size(); ++i) {
    const auto& pn = sw.point_names(i);
    const auto where_i = at("point_names", i);
    const auto field = f + "point_names[" + std::to_string(i) + "]";
    if (!is_model_point(pn.model_point()))
      fail(where_i, field + ".model_point",
           "occupant model '" + occupant_name + "' has no point '" + pn.model_point() + "'");
    if (pn.name().empty() || is_model_point(pn.name()) || named.count(pn.name()))
      fail(where_i, field + ".name",
           "'" + pn.name() + "' must be a new name: not empty, not a point of the model, " +
               "not given twice");
    named[pn.name()] = pn.model_point();
  }
  if (sw.point_names_size() == 0 && is_model_point("pelvis") && !is_model_point("thigh"))
    named["thigh"] = "pelvis";  // the source study's name for the 4-DOF model's pelvis
  std::vector<std::string> points;
  for (int i = 0; i < sw.points_size(); ++i) {
    const auto it = named.find(sw.points(i));
    const auto p = it == named.end() ? sw.points(i) : it->second;
    if (!is_model_point(p)) {
      std::string known;
      for (const auto& k : models.points) known += (known.empty() ? "" : ", ") + k;
      for (const auto& [name, model_point] : named) known += ", " + name + " = " + model_point;
      fail(at("points", i), f + "points",
           "unknown point '" + sw.points(i) + "' (known: " + known + ")");
    }
    if (std::find(points.begin(), points.end(), p) == points.end()) points.push_back(p);
  }
  if (points.empty()) points = models.points;
  plan.points = points;
  for (const auto& [name, model_point] : named) plan.point_labels[model_point] = name;
}

// Which speed keeps its time series for the report.
double timeseries_speed(const config::Sweep& sw, const element_at& at, const std::string& f) {
  double ts_speed = sw.timeseries_speed_kmh();
  if (!std::isfinite(ts_speed))
    fail(at("timeseries_speed_kmh"), f + "timeseries_speed_kmh", "must be finite");
  if (ts_speed == 0.0) {
    ts_speed = sw.speeds_kmh(0);
    for (double v : sw.speeds_kmh())
      if (std::abs(v - 40.0) < std::abs(ts_speed - 40.0)) ts_speed = v;
  }
  return ts_speed;
}

// The road of sweeps[si].roads[ri]: given inline or as a preset, validated.
config::Road sweep_road(const study_context& ctx, int si, int ri, const std::string& rf,
                        std::set<std::string>& road_names) {
  const auto& loc = ctx.loc;
  const auto& nr = ctx.c.sweeps(si).roads(ri);
  auto rat = [&](const char* field) {
    return loc.at({{"sweeps", si}, {"roads", ri}, {field, -1}});
  };
  if (!valid_name(nr.name(), false))
    fail(rat("name"), rf + "name", "road name '" + nr.name() + "' must be [A-Za-z0-9_-]+");
  if (!road_names.insert(nr.name()).second)
    fail(rat("name"), rf + "name", "duplicate road name '" + nr.name() + "'");
  config::Road road;
  if (nr.has_road() == !nr.preset().empty())
    fail(rat("name"), rf + "road", "give exactly one of `road { ... }` and `preset: \"<name>\"`");
  if (nr.has_road()) {
    road = nr.road();
    const int from = loc.line_col({{"sweeps", si}, {"roads", ri}, {"road", -1}}).first;
    road::validate_road(road, [&](const std::string& field, int occurrence) {
      return loc.field_after(field, occurrence, from) + ": field " + rf + "road." + field;
    });
  } else {
    const auto path = resolve_preset(nr.preset(), "roads", ctx.dir, rat("preset"), rf + "preset");
    const std::string road_text = common::read_text_file(path);
    common::load_config(path, road);
    road::validate_road(road, [&](const std::string& field, int occurrence) {
      const auto [l, col] = common::find_field_location(road_text, field, occurrence);
      return common::location(path.string(), l, col) + ": field " + field;
    });
  }
  return road;
}

// The cells of one road of a sweep: one per speed.
void add_road_cells(study_context& ctx, int si, int ri, const sweep_plan& plan,
                    std::set<std::string>& road_names) {
  const auto& sw = ctx.c.sweeps(si);
  const auto& nr = sw.roads(ri);
  const std::string& f = plan.f;
  const std::string& name = plan.name;
  const element_at at{ctx.loc, "sweeps", si};
  const std::string rf = f + "roads[" + std::to_string(ri) + "].";
  auto rat = [&](const char* field) {
    return ctx.loc.at({{"sweeps", si}, {"roads", ri}, {field, -1}});
  };
  const config::Road road = sweep_road(ctx, si, ri, rf, road_names);
  double duration = plan.duration_s;
  if (nr.duration_s() != 0.0) duration = nr.duration_s();
  const auto duration_ns =
      check_duration(duration, nr.duration_s() != 0.0 ? rat("duration_s") : at("duration_s"),
                     nr.duration_s() != 0.0 ? rf + "duration_s" : f + "duration_s", plan.step_ns);

  for (double v : sw.speeds_kmh()) {
    study_scenario cell;
    cell.sweep = name;
    cell.road = nr.name();
    cell.points = plan.points;
    cell.point_labels = plan.point_labels;
    cell.keep_timeseries = plan.timeseries_speed_kmh > 0.0 && v == plan.timeseries_speed_kmh;
    cell.seat_map = sw.seat_map();
    auto& s = cell.spec;
    s.id = name + "." + nr.name() + "." + format_speed(v) + "kmh";
    s.vehicle = plan.vehicle;
    s.seat_layout = plan.layout;
    s.occupant = plan.occupant;
    s.road = road;
    if (s.road.name().empty()) s.road.set_name(nr.name());
    s.speed_kmh = v;
    s.seats = plan.seats;
    s.duration_ns = duration_ns;
    s.step_ns = plan.step_ns;
    s.method =
        sw.integrator() == config::CVODE ? linear::integrator::cvode : linear::integrator::exact;
    s.coupling_mode = sw.coupling() == config::TWO_WAY ? coupling::two_way : coupling::one_way;
    if (!sw.body_weighting().empty()) s.body_weighting = sw.body_weighting();
    if (!ctx.ids.insert(s.id).second)
      fail(at("speeds_kmh"), f + "speeds_kmh", "scenario '" + s.id + "' appears twice");
    ctx.out.scenarios.push_back(std::move(cell));
  }
}

// sweeps[si]: its settings, then a cell per road and speed.
void add_sweep(study_context& ctx, int si, std::set<std::string>& sweep_names) {
  const auto& sw = ctx.c.sweeps(si);
  const element_at at{ctx.loc, "sweeps", si};
  sweep_plan plan;
  plan.f = "sweeps[" + std::to_string(si) + "].";
  const std::string& f = plan.f;
  plan.name = sweep_name(sw, si, at, f, sweep_names);
  check_sweep_lists(sw, at, f);
  plan.step_ns = sweep_step_ns(sw, at, f);
  plan.duration_s = sw.duration_s() == 0.0 ? 8.0 : sw.duration_s();
  check_duration(plan.duration_s, at("duration_s"), f + "duration_s", plan.step_ns);

  plan.vehicle = sw.vehicle().empty() ? "county29" : sw.vehicle();
  plan.layout = sw.seat_layout().empty() ? plan.vehicle : sw.seat_layout();
  plan.occupant = sw.occupant().empty() ? "source-4dof" : sw.occupant();
  const auto models = load_models(
      plan.vehicle, plan.layout, plan.occupant, [&](const char* field) { return at(field); },
      ctx.dir, f);
  plan.seats = sweep_seats(sw, models, at, f);
  read_points(sw, models, at, plan);
  plan.timeseries_speed_kmh = timeseries_speed(sw, at, f);

  std::set<std::string> road_names;
  for (int ri = 0; ri < sw.roads_size(); ++ri) add_road_cells(ctx, si, ri, plan, road_names);
}

// scenarios[i]: one explicit scenario.
void add_scenario(study_context& ctx, int i) {
  const auto& loc = ctx.loc;
  const auto& sc = ctx.c.scenarios(i);
  const std::string f = "scenarios[" + std::to_string(i) + "].";
  const element_at at{loc, "scenarios", i};
  if (!valid_name(sc.id(), true))
    fail(at("id"), f + "id", "scenario id '" + sc.id() + "' must be [A-Za-z0-9_.-]+");
  if (!ctx.ids.insert(sc.id()).second)
    fail(at("id"), f + "id", "duplicate scenario id '" + sc.id() + "'");
  if (!std::isfinite(sc.speed_kmh()) || sc.speed_kmh() <= 0.0 || sc.speed_kmh() > 200.0)
    fail(at("speed_kmh"), f + "speed_kmh",
         fmt::format("speed must be in (0, 200] km/h, got {}", sc.speed_kmh()));
  if (sc.step_ns() < 0) fail(at("step_ns"), f + "step_ns", "must be positive");
  const auto step_ns = sc.step_ns() == 0 ? 1'000'000 : sc.step_ns();
  if (const double rate = 1e9 / static_cast<double>(step_ns);
      rate < evaluator::min_sample_rate_hz || rate > evaluator::max_sample_rate_hz)
    fail(at("step_ns"), f + "step_ns",
         fmt::format("{} ns is a rate of {:g} Hz, outside 250 Hz to 10 kHz, the rates the "
                     "ISO 2631-1 filters support",
                     step_ns, rate));
  if (sc.duration_ns() < 0 || (sc.duration_ns() != 0 && sc.duration_ns() < step_ns))
    fail(at("duration_ns"), f + "duration_ns", "duration is shorter than one step");
  if (!sc.has_road()) fail(at("id"), f + "road", "field road is missing");
  const int from = loc.line_col({{"scenarios", i}, {"road", -1}}).first;
  road::validate_road(sc.road(), [&](const std::string& field, int occurrence) {
    return loc.field_after(field, occurrence, from) + ": field " + f + "road." + field;
  });
  if (sc.seats().empty()) fail(at("seats"), f + "seats", "no seats");
  study_scenario cell;
  cell.sweep = "scenarios";
  cell.spec = from_config(sc, loc.at({{"scenarios", i}}));
  cell.road = sc.road().name().empty() ? "road" : sc.road().name();
  const auto models = load_models(
      cell.spec.vehicle, cell.spec.seat_layout, cell.spec.occupant,
      [&](const char* field) { return at(field); }, ctx.dir, f);
  check_seats(
      cell.spec.seats, models, [&](int k) { return at("seats", k); }, f + "seats");
  cell.points = models.points;
  cell.keep_timeseries = true;
  ctx.out.scenarios.push_back(std::move(cell));
}

}  // namespace

const study_scenario* study::find(const std::string& id) const {
  for (const auto& s : scenarios)
    if (s.spec.id == id) return &s;
  return nullptr;
}

fs::path default_study_path() {
  return fs::path(vehicle::config_dir()) / "studies" / "default.textproto";
}

study study_from_config(const config::Study& c, const std::string& where, const std::string& text) {
  const locator loc(where, text);
  const fs::path dir = fs::path(where).parent_path();
  study out;
  out.source = where;
  out.config = c;
  out.name = c.name().empty() ? fs::path(where).stem().string() : c.name();
  if (!valid_name(out.name, true))
    fail(loc.at({{"name"}}), "name", "'" + out.name + "' must be [A-Za-z0-9_.-]+");
  out.description = c.description();
  if (c.sweeps().empty() && c.scenarios().empty())
    throw common::input_error(common::location(where, 1, 1),
                              "field sweeps: the study has no sweeps and no scenarios");

  std::set<std::string> ids, sweep_names;
  study_context ctx{c, loc, dir, ids, out};
  for (int si = 0; si < c.sweeps_size(); ++si) add_sweep(ctx, si, sweep_names);
  for (int i = 0; i < c.scenarios_size(); ++i) add_scenario(ctx, i);
  return out;
}

study load_study(const fs::path& path) {
  config::Study c;
  const std::string text = path.extension() == ".json" ? "" : common::read_text_file(path);
  try {
    common::load_config(path, c);
  } catch (const common::input_error& e) {
    // A parser error names a token; name the field of that line too ("speeds_kmh: ["fast"]").
    const auto& where = e.where();
    const auto colon = where.find(':', path.string().size());
    if (text.empty() || colon == std::string::npos) throw;
    int line = std::atoi(where.c_str() + colon + 1);
    const std::string message_text = e.what();
    // protobuf reports an unknown enum value at the token after it: find the value's own line.
    const std::string marker = "Unknown enumeration value of \"";
    if (const auto p = message_text.find(marker); p != std::string::npos) {
      const auto q = message_text.find('"', p + marker.size());
      const std::string value = message_text.substr(p + marker.size(), q - p - marker.size());
      int value_line = 0, n = 1;
      for (std::size_t i = 0; i < text.size() && n <= line; ++i) {
        if (text.compare(i, value.size(), value) == 0) value_line = n;
        if (text[i] == '\n') ++n;
      }
      if (value_line > 0 && value_line != line) {
        throw common::input_error(
            common::location(path.string(), value_line),
            message_text.substr(std::min(message_text.size(), where.size() + 2)));
      }
    }
    std::istringstream lines(text);
    std::string content;
    for (int i = 0; i < line && std::getline(lines, content);) ++i;
    const auto first = content.find_first_not_of(" \t");
    if (first == std::string::npos) throw;
    std::size_t end = first;
    while (end < content.size() &&
           (std::isalnum(static_cast<unsigned char>(content[end])) || content[end] == '_'))
      ++end;
    const std::string field = content.substr(first, end - first);
    const std::string message = e.what();
    if (field.empty() || message.find("\"" + field + "\"") != std::string::npos) throw;
    throw common::input_error(where, message.substr(std::min(message.size(), where.size() + 2)) +
                                         " (field " + field + ")");
  }
  return study_from_config(c, path.string(), text);
}

}  // namespace busride::orchestration
