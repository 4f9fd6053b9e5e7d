#include "busride/optim/parameters.hpp"

#include <fmt/format.h>
#include <fnmatch.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include "busride/common/config_dir.hpp"
#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/farm/results.hpp"
#include "busride/farm/scenario_text.hpp"
#include "busride/occupant/lumped_model.hpp"
#include "busride/vehicle/vehicle_model.hpp"
#include "road.pb.h"

namespace busride::orchestration {
namespace {

namespace fs = std::filesystem;
namespace pb = google::protobuf;
using common::input_error;

const std::vector<std::pair<std::string, config_root>>& roots() {
  static const std::vector<std::pair<std::string, config_root>> r{
      {"vehicle", config_root::vehicle},
      {"seat_layout", config_root::seat_layout},
      {"occupant", config_root::occupant},
      {"road", config_root::road}};
  return r;
}

bool numeric(const pb::FieldDescriptor* f) {
  using T = pb::FieldDescriptor;
  switch (f->cpp_type()) {
    case T::CPPTYPE_DOUBLE:
    case T::CPPTYPE_FLOAT:
    case T::CPPTYPE_INT32:
    case T::CPPTYPE_INT64:
    case T::CPPTYPE_UINT32:
    case T::CPPTYPE_UINT64:
      return true;
    default:
      return false;
  }
}

// The field an element of a repeated message is selected by: an occupant link's `mass`, else
// `name`, else `id` (a seat mount); null when it has none (then the index selects).
const pb::FieldDescriptor* key_field(const pb::Descriptor* d) {
  for (const char* k : {"mass", "name", "id"})
    if (const auto* f = d->FindFieldByName(k);
        f && f->cpp_type() == pb::FieldDescriptor::CPPTYPE_STRING && !f->is_repeated())
      return f;
  return nullptr;
}

std::string element_key(const pb::Message& m, int index) {
  if (const auto* k = key_field(m.GetDescriptor())) {
    const auto v = m.GetReflection()->GetString(m, k);
    if (!v.empty()) return v;
  }
  return std::to_string(index);
}

bool selector_matches(const std::string& selector, const std::string& key) {
  return ::fnmatch(selector.c_str(), key.c_str(), 0) == 0;
}

void collect_paths(const pb::Message& m, const std::string& prefix, std::vector<std::string>& out,
                   int depth) {
  if (depth > 6) return;
  const auto* d = m.GetDescriptor();
  const auto* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const auto* f = d->field(i);
    const std::string here = prefix + "." + f->name();
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (f->is_repeated()) {
        for (int j = 0; j < r->FieldSize(m, f); ++j) {
          const auto& e = r->GetRepeatedMessage(m, f, j);
          collect_paths(e, here + "[" + element_key(e, j) + "]", out, depth + 1);
        }
      } else {
        collect_paths(r->GetMessage(m, f), here, out, depth + 1);
      }
    } else if (numeric(f) && !f->is_repeated()) {
      out.push_back(here);
    }
  }
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

[[noreturn]] void refuse(const pb::Message& root_message, const parameter_path& path,
                         const std::string& where, const std::string& why) {
  const auto near = closest(path.text, valid_paths(root_message, to_string(path.root)));
  std::string list;
  for (const auto& n : near) list += (list.empty() ? "" : ", ") + n;
  throw input_error(where, "parameter '" + path.text + "': " + why +
                               (list.empty() ? "" : " (closest valid paths: " + list + ")"));
}

// Fields whose name says they cannot be negative (a spring, a damper, a mass, a frequency, a
// duration), checked on the bounds before the model's own validation.
bool non_negative_field(const std::string& name) {
  for (const char* s : {"stiffness", "damping", "mass", "_kg", "_hz", "inertia", "_ratio"})
    if (name.find(s) != std::string::npos) return true;
  return false;
}

bool looks_like_path(const std::string& s) {
  return s.find('/') != std::string::npos || fs::path(s).has_extension();
}

fs::path resolve(const std::string& reference, const char* kind) {
  if (looks_like_path(reference)) return fs::absolute(reference);
  return common::config_dir() / kind / (reference + ".textproto");
}

std::unique_ptr<pb::Message> new_message(config_root root) {
  switch (root) {
    case config_root::vehicle:
      return std::make_unique<config::Vehicle>();
    case config_root::seat_layout:
      return std::make_unique<config::SeatLayout>();
    case config_root::occupant:
      return std::make_unique<config::lumped_occupant_model>();
    case config_root::road:
      return std::make_unique<config::Road>();
  }
  return nullptr;
}

const char* kind_dir(config_root root) {
  switch (root) {
    case config_root::vehicle:
      return "vehicles";
    case config_root::seat_layout:
      return "seats";
    case config_root::occupant:
      return "occupants";
    case config_root::road:
      return "roads";
  }
  return "";
}

std::string reference_of(const scenario& s, config_root root) {
  switch (root) {
    case config_root::vehicle:
      return s.vehicle;
    case config_root::seat_layout:
      return s.seat_layout;
    case config_root::occupant:
      return s.occupant;
    case config_root::road:
      return {};
  }
  return {};
}

// The model's own validation of a changed config (the same a run does), so a value the model
// refuses is refused here with the model's message.
void validate_config(const pb::Message& m, config_root root, const std::string& where) {
  switch (root) {
    case config_root::vehicle:
      (void)vehicle::vehicle_model::from_config(static_cast<const config::Vehicle&>(m), where);
      break;
    case config_root::occupant:
      (void)occupant::lumped_model(static_cast<const config::lumped_occupant_model&>(m), where);
      break;
    default:
      break;
  }
}

std::string to_text(const pb::Message& m) {
  std::string out;
  pb::TextFormat::Printer printer;
  printer.PrintToString(m, &out);
  return out;
}

}  // namespace

std::string to_string(config_root r) {
  for (const auto& [name, root] : roots())
    if (root == r) return name;
  return "?";
}

parameter_path parse_parameter_path(const std::string& text, const std::string& where) {
  parameter_path p;
  p.text = text;
  const auto fail = [&](const std::string& why) -> parameter_path {
    throw input_error(where, "parameter path '" + text + "': " + why);
  };
  std::size_t i = 0;
  const auto dot = text.find('.');
  const std::string root = text.substr(0, dot);
  const auto found =
      std::find_if(roots().begin(), roots().end(), [&](const auto& r) { return r.first == root; });
  if (found == roots().end())
    return fail("must start with vehicle., seat_layout., occupant. or road. (got '" + root + "')");
  p.root = found->second;
  if (dot == std::string::npos) return fail("names no field");
  i = dot + 1;
  while (i <= text.size()) {
    path_segment s;
    std::size_t j = i;
    while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) || text[j] == '_'))
      ++j;
    s.field = text.substr(i, j - i);
    if (s.field.empty()) return fail(fmt::format("expected a field name at character {}", i + 1));
    if (j < text.size() && text[j] == '[') {
      const auto close = text.find(']', j);
      if (close == std::string::npos) return fail("a '[' is not closed");
      s.selector = text.substr(j + 1, close - j - 1);
      s.has_selector = true;
      if (s.selector.empty()) return fail("an empty selector []");
      j = close + 1;
    }
    p.segments.push_back(std::move(s));
    if (j == text.size()) break;
    if (text[j] != '.') return fail(fmt::format("unexpected '{}' at character {}", text[j], j + 1));
    i = j + 1;
  }
  return p;
}

std::vector<std::pair<pb::Message*, const pb::FieldDescriptor*>> resolve_fields(
    pb::Message& message, const parameter_path& path, const std::string& where) {
  std::vector<pb::Message*> current{&message};
  for (std::size_t s = 0; s < path.segments.size(); ++s) {
    const auto& seg = path.segments[s];
    const bool last = s + 1 == path.segments.size();
    std::vector<pb::Message*> next;
    for (auto* m : current) {
      const auto* f = m->GetDescriptor()->FindFieldByName(seg.field);
      if (!f) refuse(message, path, where, "no field '" + seg.field + "'");
      const auto* r = m->GetReflection();
      if (f->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE) {
        if (!last) refuse(message, path, where, "'" + seg.field + "' is a number, not a message");
        if (seg.has_selector || f->is_repeated() || !numeric(f))
          refuse(message, path, where, "'" + seg.field + "' is not a single number");
        continue;
      }
      if (last) refuse(message, path, where, "'" + seg.field + "' is a message, not a number");
      if (f->is_repeated()) {
        if (!seg.has_selector)
          refuse(message, path, where,
                 "'" + seg.field + "' is repeated: select elements with [..]");
        for (int j = 0; j < r->FieldSize(*m, f); ++j) {
          auto* e = r->MutableRepeatedMessage(m, f, j);
          if (selector_matches(seg.selector, element_key(*e, j))) next.push_back(e);
        }
      } else {
        if (seg.has_selector)
          refuse(message, path, where, "'" + seg.field + "' is not repeated: drop the [..]");
        next.push_back(r->MutableMessage(m, f));
      }
    }
    if (last) {
      std::vector<std::pair<pb::Message*, const pb::FieldDescriptor*>> out;
      for (auto* m : current) out.emplace_back(m, m->GetDescriptor()->FindFieldByName(seg.field));
      return out;
    }
    if (next.empty())
      refuse(message, path, where, "'" + seg.field + "[" + seg.selector + "]' matches no element");
    current = std::move(next);
  }
  refuse(message, path, where, "names no field");
}

void set_parameter(pb::Message& message, const parameter_path& path, double value,
                   const std::string& where) {
  for (auto& [m, f] : resolve_fields(message, path, where)) {
    const auto* r = m->GetReflection();
    using T = pb::FieldDescriptor;
    switch (f->cpp_type()) {
      case T::CPPTYPE_DOUBLE:
        r->SetDouble(m, f, value);
        break;
      case T::CPPTYPE_FLOAT:
        r->SetFloat(m, f, static_cast<float>(value));
        break;
      case T::CPPTYPE_INT32:
        r->SetInt32(m, f, static_cast<std::int32_t>(std::llround(value)));
        break;
      case T::CPPTYPE_INT64:
        r->SetInt64(m, f, std::llround(value));
        break;
      case T::CPPTYPE_UINT32:
        r->SetUInt32(m, f, static_cast<std::uint32_t>(std::llround(std::max(0.0, value))));
        break;
      case T::CPPTYPE_UINT64:
        r->SetUInt64(m, f, static_cast<std::uint64_t>(std::llround(std::max(0.0, value))));
        break;
      default:
        break;
    }
  }
}

double get_parameter(pb::Message& message, const parameter_path& path, const std::string& where) {
  const auto fields = resolve_fields(message, path, where);
  const auto& [m, f] = fields.front();
  const auto* r = m->GetReflection();
  using T = pb::FieldDescriptor;
  switch (f->cpp_type()) {
    case T::CPPTYPE_DOUBLE:
      return r->GetDouble(*m, f);
    case T::CPPTYPE_FLOAT:
      return r->GetFloat(*m, f);
    case T::CPPTYPE_INT32:
      return r->GetInt32(*m, f);
    case T::CPPTYPE_INT64:
      return static_cast<double>(r->GetInt64(*m, f));
    case T::CPPTYPE_UINT32:
      return r->GetUInt32(*m, f);
    case T::CPPTYPE_UINT64:
      return static_cast<double>(r->GetUInt64(*m, f));
    default:
      return 0;
  }
}

std::vector<std::string> valid_paths(const pb::Message& message, const std::string& root) {
  std::vector<std::string> out;
  collect_paths(message, root, out, 0);
  return out;
}

std::vector<std::string> closest(const std::string& text,
                                 const std::vector<std::string>& candidates, std::size_t count) {
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const auto& c : candidates) scored.emplace_back(edit_distance(text, c), c);
  std::stable_sort(scored.begin(), scored.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (std::size_t i = 0; i < scored.size() && out.size() < count; ++i)
    out.push_back(scored[i].second);
  return out;
}

design_parameter parse_design_parameter(const std::string& spec, const std::string& where) {
  const auto eq = spec.rfind('=');
  const auto colon = spec.rfind(':');
  if (eq == std::string::npos || colon == std::string::npos || colon < eq)
    throw input_error(where, "expected PATH=LO:HI, got '" + spec + "'");
  design_parameter p;
  p.path = parse_parameter_path(spec.substr(0, eq), where);
  const auto number = [&](const std::string& s, const char* what) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || s.empty() || !std::isfinite(v))
      throw input_error(where, fmt::format("'{}': {} '{}' is not a finite number", spec, what, s));
    return v;
  };
  p.lo = number(spec.substr(eq + 1, colon - eq - 1), "LO");
  p.hi = number(spec.substr(colon + 1), "HI");
  if (!(p.lo < p.hi)) throw input_error(where, fmt::format("'{}': LO must be below HI", spec));
  if (p.lo < 0 && non_negative_field(p.path.segments.back().field))
    throw input_error(where, fmt::format("'{}': {} cannot be negative (LO = {:g})", spec,
                                         p.path.segments.back().field, p.lo));
  return p;
}

design_space::design_space(const study& st, std::vector<design_parameter> parameters)
    : study_(st), parameters_(std::move(parameters)) {
  if (parameters_.empty()) throw input_error("--vary", "no parameter to vary");
  std::set<config_root> used;
  for (const auto& p : parameters_) used.insert(p.path.root);
  for (const auto root : used) {
    if (root == config_root::road) continue;
    auto& list = configs_[root];
    for (const auto& cell : study_.scenarios) {
      const auto ref = reference_of(cell.spec, root);
      if (std::any_of(list.begin(), list.end(),
                      [&](const loaded& l) { return l.reference == ref; }))
        continue;
      loaded l;
      l.reference = ref;
      l.path = resolve(ref, kind_dir(root));
      if (root == config_root::occupant && l.path.extension() == ".fmu")
        throw input_error(ref, "an FMU occupant has no parameters to vary");
      if (!fs::exists(l.path))
        throw input_error(ref, "no such " + to_string(root) + " file " + l.path.string());
      l.message = new_message(root);
      common::load_config(l.path, *l.message);
      if (root == config_root::vehicle) {
        // A copy lives elsewhere: its modes file must still be found.
        auto& v = static_cast<config::Vehicle&>(*l.message);
        if (v.has_flexible_body() && !v.flexible_body().modes_file().empty() &&
            fs::path(v.flexible_body().modes_file()).is_relative())
          v.mutable_flexible_body()->set_modes_file(
              (l.path.parent_path() / v.flexible_body().modes_file()).string());
      }
      list.push_back(std::move(l));
    }
  }
  // Every path against every config it touches, and both bounds through the model's validation.
  for (const auto& p : parameters_) {
    const std::string where = "--vary " + p.path.text;
    if (p.path.root == config_root::road) {
      for (const auto& cell : study_.scenarios) {
        config::Road road = cell.spec.road;
        (void)resolve_fields(road, p.path, where);
      }
      config::Road road = study_.scenarios.front().spec.road;
      start_.push_back(get_parameter(road, p.path, where));
      continue;
    }
    auto& list = configs_.at(p.path.root);
    for (auto& l : list) {
      (void)resolve_fields(*l.message, p.path, where);
      for (const double bound : {p.lo, p.hi}) {
        std::unique_ptr<pb::Message> copy(l.message->New());
        copy->CopyFrom(*l.message);
        set_parameter(*copy, p.path, bound, where);
        try {
          validate_config(*copy, p.path.root, l.path.string());
        } catch (const std::exception& e) {
          throw input_error(
              where, fmt::format("the bound {:g} is not a valid value: {}", bound, e.what()));
        }
      }
    }
    start_.push_back(get_parameter(*list.front().message, p.path, where));
  }
}

const design_space::loaded& design_space::find(config_root root,
                                               const std::string& reference) const {
  for (const auto& l : configs_.at(root))
    if (l.reference == reference) return l;
  throw std::logic_error("design_space: no config " + reference);
}

std::unique_ptr<pb::Message> design_space::apply(const loaded& l, config_root root,
                                                 const std::vector<double>& x) const {
  std::unique_ptr<pb::Message> copy(l.message->New());
  copy->CopyFrom(*l.message);
  for (std::size_t i = 0; i < parameters_.size(); ++i)
    if (parameters_[i].path.root == root)
      set_parameter(*copy, parameters_[i].path, x.at(i), "--vary " + parameters_[i].path.text);
  return copy;
}

study design_space::materialise(const std::vector<double>& x, const fs::path& dir) const {
  fs::create_directories(dir);
  study out = study_;
  std::map<std::pair<config_root, std::string>, std::string> written;
  for (const auto& [root, list] : configs_) {
    for (std::size_t k = 0; k < list.size(); ++k) {
      const auto copy = apply(list[k], root, x);
      const fs::path file =
          fs::absolute(dir / (to_string(root) + (list.size() > 1 ? fmt::format("-{}", k + 1) : "") +
                              ".textproto"));
      write_file_atomically(file, to_text(*copy));
      written[{root, list[k].reference}] = file.string();
    }
  }
  for (auto& cell : out.scenarios) {
    auto& s = cell.spec;
    if (auto it = written.find({config_root::vehicle, s.vehicle}); it != written.end())
      s.vehicle = it->second;
    if (auto it = written.find({config_root::seat_layout, s.seat_layout}); it != written.end())
      s.seat_layout = it->second;
    else
      s.seat_layout =
          looks_like_path(s.seat_layout) ? fs::absolute(s.seat_layout).string() : s.seat_layout;
    if (auto it = written.find({config_root::occupant, s.occupant}); it != written.end())
      s.occupant = it->second;
    for (std::size_t i = 0; i < parameters_.size(); ++i)
      if (parameters_[i].path.root == config_root::road)
        set_parameter(s.road, parameters_[i].path, x.at(i), "--vary " + parameters_[i].path.text);
  }
  return out;
}

void design_space::write_configs(const std::vector<double>& x, const fs::path& dir) const {
  const auto st = materialise(x, dir);
  // The written files by absolute path: a study's sweeps pass their config paths to the runs as
  // written, so a path relative to the study file would be read relative to the working folder.
  const auto relative = [](const std::string& ref) { return ref; };
  const bool road_parameters =
      std::any_of(parameters_.begin(), parameters_.end(),
                  [](const auto& p) { return p.path.root == config_root::road; });
  config::Study cfg;
  if (!road_parameters && !study_.source.empty()) {
    // The study as written, its sweeps naming the written files: the same grid, points and
    // report. Relative paths of the original are made absolute (this file lives elsewhere).
    cfg = study_.config;
    cfg.clear_optimization();
    const fs::path base = fs::absolute(study_.source).parent_path();
    const auto moved = [&](const std::string& ref) {
      return looks_like_path(ref) && fs::path(ref).is_relative() && fs::exists(base / ref)
                 ? (base / ref).string()
                 : ref;
    };
    for (auto& sw : *cfg.mutable_sweeps()) {
      const auto cell = std::find_if(st.scenarios.begin(), st.scenarios.end(),
                                     [&](const auto& c) { return c.sweep == sw.name(); });
      if (cell == st.scenarios.end()) continue;
      sw.set_vehicle(relative(cell->spec.vehicle));
      sw.set_seat_layout(relative(cell->spec.seat_layout));
      sw.set_occupant(relative(cell->spec.occupant));
      for (auto& r : *sw.mutable_roads())
        if (!r.preset().empty()) r.set_preset(moved(r.preset()));
    }
    cfg.clear_scenarios();
    for (const auto& cell : st.scenarios)
      if (cell.sweep == "scenarios") {
        auto c = common::to_config(cell.spec);
        c.set_vehicle(relative(c.vehicle()));
        c.set_seat_layout(relative(c.seat_layout()));
        c.set_occupant(relative(c.occupant()));
        *cfg.add_scenarios() = c;
      }
  } else {
    // A study of explicit scenarios: the exact cells that ran, naming the written files.
    cfg.set_name(study_.name);
    for (const auto& cell : st.scenarios) {
      auto c = common::to_config(cell.spec);
      c.set_vehicle(relative(c.vehicle()));
      c.set_seat_layout(relative(c.seat_layout()));
      c.set_occupant(relative(c.occupant()));
      *cfg.add_scenarios() = c;
    }
  }
  cfg.set_name(study_.name + "-optimised");
  cfg.set_description("Study '" + study_.name +
                      "' with the optimised configs of this folder (busride optimize).");
  write_file_atomically(dir / "study.textproto",
                        "# Written by busride optimize: the optimised design.\n" + to_text(cfg));
}

config::Vehicle design_space::vehicle_at(const std::vector<double>& x) const {
  const auto& ref = study_.scenarios.front().spec.vehicle;
  if (auto it = configs_.find(config_root::vehicle); it != configs_.end()) {
    auto copy = apply(find(config_root::vehicle, ref), config_root::vehicle, x);
    return static_cast<const config::Vehicle&>(*copy);
  }
  config::Vehicle v;
  common::load_config(resolve(ref, "vehicles"), v);
  return v;
}

std::string design_space::vehicle_source() const {
  return resolve(study_.scenarios.front().spec.vehicle, "vehicles").string();
}

}  // namespace busride::orchestration
