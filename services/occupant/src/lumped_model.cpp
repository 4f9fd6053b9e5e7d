#include "busride/occupant/lumped_model.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "occupant.pb.h"

namespace busride::occupant {
namespace {

constexpr const char* floor_name = "floor";

std::size_t offset_of(const std::string& text, int line, int column) {
  std::size_t offset = 0;
  for (int l = 1; l < line && offset < text.size(); ++offset)
    if (text[offset] == '\n') ++l;
  return std::min(text.size(), offset + static_cast<std::size_t>(std::max(column, 1) - 1));
}

// Finds where a validation error lives in the text-format source: the `field` inside the
// `index`-th top-level `block` ("masses" or "links"), falling back to the block itself.
class error_locator {
 public:
  error_locator(std::string source, std::string text)
      : source_(std::move(source)), text_(std::move(text)) {
    for (const char* block : {"masses", "links"}) {
      for (int i = 0;; ++i) {
        const auto [line, column] = common::find_field_location(text_, block, i);
        if (line == 0) break;
        starts_[block].push_back(offset_of(text_, line, column));
      }
    }
  }

  [[noreturn]] void fail(const std::string& block, int index, const std::string& field,
                         const std::string& what, int field_occurrence = 0) const {
    std::ostringstream name;
    name << block << '[' << index << ']';
    if (!field.empty()) {
      name << '.' << field;
      if (field == "aliases") name << '[' << field_occurrence << ']';
    }
    throw common::input_error(where(block, index, field, field_occurrence),
                              "field " + name.str() + ": " + what);
  }

  [[noreturn]] void fail_top(const std::string& field, const std::string& what) const {
    const auto [line, column] = common::find_field_location(text_, field);
    throw common::input_error(common::location(source_, line, column),
                              "field " + field + ": " + what);
  }

 private:
  std::string where(const std::string& block, int index, const std::string& field,
                    int field_occurrence) const {
    const auto found = starts_.find(block);
    if (found == starts_.end() || index >= static_cast<int>(found->second.size())) return source_;
    const std::size_t begin = found->second[index];
    std::size_t end = text_.size();
    for (const auto& [other, starts] : starts_)
      for (std::size_t s : starts)
        if (s > begin) end = std::min(end, s);
    const auto [block_line, block_column] = line_column(begin);
    if (!field.empty()) {
      const std::string body = text_.substr(begin, end - begin);
      const auto [line, column] = common::find_field_location(body, field, field_occurrence);
      if (line > 0)
        return common::location(source_, block_line + line - 1,
                                line == 1 ? block_column + column - 1 : column);
    }
    return common::location(source_, block_line, block_column);
  }

  std::pair<int, int> line_column(std::size_t offset) const {
    int line = 1;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i < offset; ++i)
      if (text_[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    return {line, static_cast<int>(offset - line_start) + 1};
  }

  std::string source_;
  std::string text_;
  std::map<std::string, std::vector<std::size_t>> starts_;
};

std::string number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

lumped_model::lumped_model(const config::lumped_occupant_model& spec,
                           const std::string& source_name, const std::string& text) {
  const error_locator locate(source_name, text);
  name_ = spec.name().empty() ? std::filesystem::path(source_name).stem().string() : spec.name();
  const int n = spec.masses_size();
  if (n == 0) locate.fail_top("masses", "a model needs at least one mass");

  // Masses and the point names they carry.
  std::map<std::string, int> dof_of;
  std::set<std::string> points_seen;
  Eigen::VectorXd masses(n);
  std::vector<std::string> dof_names;
  for (int i = 0; i < n; ++i) {
    const auto& m = spec.masses(i);
    if (m.name().empty()) locate.fail("masses", i, "name", "a mass needs a name");
    if (m.name() == floor_name)
      locate.fail("masses", i, "name", "'floor' is reserved for the seat mount");
    if (!points_seen.insert(m.name()).second)
      locate.fail("masses", i, "name", "duplicate point name '" + m.name() + "'");
    if (!std::isfinite(m.mass_kg()) || !(m.mass_kg() > 0.0))
      locate.fail("masses", i, "mass_kg",
                  "mass must be finite and > 0, got " + number(m.mass_kg()) + " kg");
    dof_of[m.name()] = i;
    dof_names.push_back(m.name());
    masses(i) = m.mass_kg();
    point_names_.push_back(m.name());
    point_dofs_.push_back(i);
    for (int a = 0; a < m.aliases_size(); ++a) {
      const std::string& alias = m.aliases(a);
      if (alias.empty() || alias == floor_name)
        locate.fail("masses", i, "aliases", "alias must be a non-empty name other than 'floor'", a);
      if (!points_seen.insert(alias).second)
        locate.fail("masses", i, "aliases", "duplicate point name '" + alias + "'", a);
      point_names_.push_back(alias);
      point_dofs_.push_back(i);
    }
  }
  rigid_seat_ = spec.rigid_seat();
  if (rigid_seat_) {
    // On a rigid seat the seat surface is the floor: a "seat" mass would be a second seat.
    for (int i = 0; i < n; ++i) {
      const auto& m = spec.masses(i);
      if (m.name() == "seat")
        locate.fail("masses", i, "name",
                    "no mass may be 'seat' when rigid_seat is true (the seat surface moves with "
                    "the floor)");
      for (int a = 0; a < m.aliases_size(); ++a)
        if (m.aliases(a) == "seat")
          locate.fail("masses", i, "aliases",
                      "no alias may be 'seat' when rigid_seat is true (the seat surface moves "
                      "with the floor)",
                      a);
    }
  } else if (!points_seen.count("seat")) {
    locate.fail_top("masses",
                    "the model needs a point named 'seat' (or rigid_seat: true for a body on a "
                    "rigid seat)");
  }
  rigid_mass_kg_ = spec.rigid_mass_kg();
  if (!std::isfinite(rigid_mass_kg_) || rigid_mass_kg_ < 0.0)
    locate.fail_top("rigid_mass_kg",
                    "mass must be finite and >= 0, got " + number(rigid_mass_kg_) + " kg");
  if (rigid_mass_kg_ > 0.0 && !rigid_seat_)
    locate.fail_top("rigid_mass_kg",
                    "a mass moving rigidly with the seat surface needs rigid_seat: true");

  // Links: K += k·g·gᵀ, C += c·g·gᵀ with g the gradient of the link's deflection.
  Eigen::MatrixXd stiffness = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd damping = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd floor_k = Eigen::VectorXd::Zero(n), floor_c = Eigen::VectorXd::Zero(n);
  std::vector<std::vector<int>> spring_neighbours(n + 1);  // index n is the floor
  for (int l = 0; l < spec.links_size(); ++l) {
    const auto& link = spec.links(l);
    const auto child = dof_of.find(link.mass());
    if (child == dof_of.end())
      locate.fail("links", l, "mass", "unknown mass '" + link.mass() + "'");
    const bool to_floor = link.parent() == floor_name;
    const auto parent = dof_of.find(link.parent());
    if (!to_floor && parent == dof_of.end())
      locate.fail("links", l, "parent",
                  "unknown parent '" + link.parent() + "' (a mass name or 'floor')");
    if (!to_floor && parent->second == child->second)
      locate.fail("links", l, "parent", "a link cannot join a mass to itself");
    const double k = link.stiffness_n_per_m(), c = link.damping_n_s_per_m();
    if (!std::isfinite(k) || k < 0.0)
      locate.fail("links", l, "stiffness_n_per_m",
                  "stiffness must be finite and >= 0, got " + number(k) + " N/m");
    if (!std::isfinite(c) || c < 0.0)
      locate.fail("links", l, "damping_n_s_per_m",
                  "damping must be finite and >= 0, got " + number(c) + " N·s/m");
    if (k == 0.0 && c == 0.0) locate.fail("links", l, "", "link has neither stiffness nor damping");
    const double limit = link.travel_limit_m(), stop = link.end_stop_stiffness_n_per_m();
    if (!std::isfinite(limit) || limit < 0.0)
      locate.fail("links", l, "travel_limit_m",
                  "travel limit must be finite and > 0 (0: none), got " + number(limit) + " m");
    if (!std::isfinite(stop) || stop < 0.0)
      locate.fail(
          "links", l, "end_stop_stiffness_n_per_m",
          "end-stop stiffness must be finite and > 0 (0: none), got " + number(stop) + " N/m");
    if (stop > 0.0 && limit == 0.0)
      locate.fail("links", l, "end_stop_stiffness_n_per_m",
                  "an end stop needs the travel_limit_m where it engages");
    if (limit > 0.0) {
      if (!to_floor || link.mass() != "seat")
        locate.fail("links", l, "travel_limit_m",
                    "a travel limit belongs to the seat's link to the floor (mass \"seat\", "
                    "parent \"floor\")");
      if (travel_) locate.fail("links", l, "travel_limit_m", "the seat has a travel limit already");
      travel_ = seat_travel_stop{child->second, limit, stop, {}};
    }
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    g(child->second) = 1.0;
    if (to_floor) {
      floor_k(child->second) += k;
      floor_c(child->second) += c;
    } else {
      g(parent->second) = -1.0;
    }
    stiffness += k * g * g.transpose();
    damping += c * g * g.transpose();
    if (k > 0.0) {
      const int other = to_floor ? n : parent->second;
      spring_neighbours[child->second].push_back(other);
      spring_neighbours[other].push_back(child->second);
    }
  }

  // Every mass needs a spring path to the floor, or K is singular and the model drifts.
  std::vector<bool> reached(n + 1, false);
  std::vector<int> frontier{n};
  reached[n] = true;
  while (!frontier.empty()) {
    const int node = frontier.back();
    frontier.pop_back();
    for (int next : spring_neighbours[node])
      if (!reached[next]) {
        reached[next] = true;
        frontier.push_back(next);
      }
  }
  for (int i = 0; i < n; ++i)
    if (!reached[i])
      locate.fail("masses", i, "name",
                  "mass '" + spec.masses(i).name() +
                      "' is not connected to the floor through springs (links)");

  absolute_.mass = masses.asDiagonal();
  absolute_.damping = damping;
  absolute_.stiffness = stiffness;
  absolute_.input.resize(n, 2);
  absolute_.input.col(0) = floor_k;
  absolute_.input.col(1) = floor_c;
  absolute_.dof_names = dof_names;
  absolute_.input_names = {"z_floor", "z_dot_floor"};

  relative_ = absolute_;
  relative_.input = -masses;  // −M·1
  relative_.input_names = {"z_ddot_floor"};

  // Outputs: point accelerations (absolute), then the seat-mount force on the floor.
  const int points = static_cast<int>(point_names_.size());
  auto build = [&](const linear::second_order_system& sys, bool relative) {
    const linear::output_map acc = linear::acceleration_outputs(sys);
    linear::output_map out;
    out.c.resize(points + 1, 2 * n);
    out.d.resize(points + 1, sys.inputs());
    for (int p = 0; p < points; ++p) {
      out.c.row(p) = acc.c.row(point_dofs_[p]);
      out.d.row(p) = acc.d.row(point_dofs_[p]);
      // Absolute acceleration = q̈_r + a_floor; M⁻¹(−M·1) + 1 is zero analytically.
      if (relative) out.d(p, 0) = 0.0;
    }
    out.c.row(points) << floor_k.transpose(), floor_c.transpose();
    if (relative) {
      // The rigid mass rides on the seat surface: the floor pushes it with m·a_floor, so it
      // pushes the floor with −m·a_floor.
      out.d(points, 0) = -rigid_mass_kg_;
    } else {
      out.d(points, 0) = -floor_k.sum();
      out.d(points, 1) = -floor_c.sum();
    }
    out.names = point_names_;
    out.names.push_back("seat_force");
    return out;
  };
  absolute_outputs_ = build(absolute_, false);
  relative_outputs_ = build(relative_, true);
  if (travel_) {
    travel_->output_gain = Eigen::VectorXd::Zero(points + 1);
    for (int p = 0; p < points; ++p)
      if (point_dofs_[p] == travel_->dof) travel_->output_gain(p) = 1.0 / masses(travel_->dof);
    travel_->output_gain(points) = -1.0;  // the stop's reaction on the floor
  }
}

const linear::output_map& lumped_model::absolute_outputs() const {
  if (rigid_mass_kg_ > 0.0)
    throw common::input_error(
        "occupant model '" + name_ + "'",
        "its rigid_mass_kg rides on the seat surface, and its seat force needs the floor "
        "acceleration, which the displacement input (z, ż) does not carry: run it with the "
        "acceleration input");
  return absolute_outputs_;
}

lumped_model lumped_model::from_file(const std::filesystem::path& path) {
  config::lumped_occupant_model spec;
  common::load_config(path, spec);
  const bool is_text = path.extension() != ".json";
  return lumped_model(spec, path.string(), is_text ? common::read_text_file(path) : std::string());
}

}  // namespace busride::occupant
