#include "busride/vehicle/vehicle_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <utility>

#include "busride/common/config_dir.hpp"
#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/vehicle/fe_body.hpp"

namespace busride::vehicle {
namespace {

using common::input_error;

// Thresholds of the plausibility warnings (why: see each use).
constexpr double min_plausible_mode_hz = 0.2;     // below any suspension mode of a road vehicle
constexpr double min_plausible_tyre_n_m = 0.2e6;  // half the softest truck tyre (0.4 MN/m)
constexpr double max_plausible_tyre_n_m = 2.0e6;  // a dual pair modelled as one is ~1.6 MN/m
constexpr double max_plausible_tyre_deflection_m = 0.1;
constexpr double mass_tolerance = 0.02;

std::string fmt_num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// Locates a nested field ("bodies"#2 then "mass_kg") in text-format source for messages.
class locator {
 public:
  locator(std::string file, std::string text) : file_(std::move(file)), text_(std::move(text)) {}

  // path: (field name, occurrence within the enclosing block found so far).
  std::string where(const std::vector<std::pair<std::string, int>>& path) const {
    if (text_.empty()) return file_;
    std::size_t offset = 0;
    int line = 0, column = 0;
    for (const auto& [field, occurrence] : path) {
      const auto [l, c] = common::find_field_location(text_.substr(offset), field, occurrence);
      if (l == 0) break;
      const int base_line = line == 0 ? 1 : line;
      const int new_line = base_line + l - 1;
      const int new_col = l == 1 ? (line == 0 ? c : column + c - 1) : c;
      line = new_line;
      column = new_col;
      offset = offset_of(line, column);
    }
    return common::location(file_, line, column);
  }

 private:
  std::size_t offset_of(int line, int column) const {
    std::size_t pos = 0;
    for (int l = 1; l < line && pos < text_.size(); ++pos)
      if (text_[pos] == '\n') ++l;
    return std::min(text_.size(), pos + static_cast<std::size_t>(column - 1));
  }
  std::string file_;
  std::string text_;
};

struct dof_indices {
  int heave = -1, pitch = -1, roll = -1;
};

std::string dof_suffix(config::Dof d) {
  switch (d) {
    case config::HEAVE:
      return "heave";
    case config::PITCH:
      return "pitch";
    case config::ROLL:
      return "roll";
    default:
      return "unspecified";
  }
}

}  // namespace

namespace detail {

// from_config's state while it reads a vehicle, one step per part of the configuration; the
// steps run in from_config's order (each uses what the earlier ones set).
struct model_builder {
  model_builder(const config::Vehicle& cfg, const std::string& where, const std::string& text)
      : cfg(cfg), where(where), loc(where, text) {
    model.name_ = cfg.name().empty() ? where : cfg.name();
  }

  [[noreturn]] void fail(const std::vector<std::pair<std::string, int>>& path,
                         const std::string& field, const std::string& what) const {
    throw input_error(loc.where(path), field + ": " + what);
  }
  void require_finite(double v, const std::vector<std::pair<std::string, int>>& path,
                      const std::string& field) const {
    if (!std::isfinite(v)) fail(path, field, "must be finite, got " + fmt_num(v));
  }

  void add_bodies();
  void add_flexible_body();
  void set_floor_body();
  void add_contacts();
  void start_matrices();
  Eigen::VectorXd point_gradient(int b, const config::BodyPoint& p,
                                 const std::vector<std::pair<std::string, int>>& at,
                                 const std::string& label) const;
  void add_elements();
  void add_torsion_springs();
  void warn_mirrored_pairs();
  void solve_static_equilibrium();
  void compute_axle_loads();
  void set_floor_height();
  void set_included_occupant_mass();
  void warn_implausible_masses();
  void warn_soft_modes();

  const config::Vehicle& cfg;
  const std::string& where;
  const locator loc;
  vehicle_model model;
  linear::second_order_system& sys = model.system_;
  std::map<std::string, int> body_index;
  std::vector<dof_indices> body_dofs;
  std::vector<double> diag_mass;
  std::string floor_name;
  int n = 0;  // DOFs: the rigid ones, then the flexible body's modal coordinates
  std::map<std::string, int> contact_index;
  int nc = 0;
  struct road_spring {
    int contact;
    double k;
    Eigen::VectorXd g;
    std::string name;
  };
  std::vector<road_spring> road_springs;
};

void model_builder::add_bodies() {
  // ---- bodies and DOFs ----
  if (cfg.bodies_size() == 0) fail({{"bodies", 0}}, "bodies", "a vehicle needs at least one body");
  for (int b = 0; b < cfg.bodies_size(); ++b) {
    const auto& body = cfg.bodies(b);
    const std::string field = "bodies[" + std::to_string(b) + "]";
    const std::vector<std::pair<std::string, int>> at{{"bodies", b}};
    if (body.name().empty()) fail(at, field + ".name", "a body needs a name");
    const std::string label = field + " '" + body.name() + "'";
    if (body_index.count(body.name())) fail(at, label, "duplicate body name");
    require_finite(body.mass_kg(), {{"bodies", b}, {"mass_kg", 0}}, label + ".mass_kg");
    require_finite(body.pitch_inertia_kg_m2(), {{"bodies", b}, {"pitch_inertia_kg_m2", 0}},
                   label + ".pitch_inertia_kg_m2");
    require_finite(body.roll_inertia_kg_m2(), {{"bodies", b}, {"roll_inertia_kg_m2", 0}},
                   label + ".roll_inertia_kg_m2");
    require_finite(body.x_m(), {{"bodies", b}, {"x_m", 0}}, label + ".x_m");
    require_finite(body.y_m(), {{"bodies", b}, {"y_m", 0}}, label + ".y_m");
    if (!(body.mass_kg() > 0.0))
      fail({{"bodies", b}, {"mass_kg", 0}}, label + ".mass_kg",
           "must be > 0, got " + fmt_num(body.mass_kg()));
    if (body.pitch_inertia_kg_m2() < 0.0 || body.roll_inertia_kg_m2() < 0.0)
      fail(at, label, "inertias must not be negative");
    if (body.dofs_size() == 0) fail(at, label + ".dofs", "a body needs at least one DOF");
    body_index[body.name()] = b;
    dof_indices idx;
    for (int d = 0; d < body.dofs_size(); ++d) {
      const auto dof = body.dofs(d);
      int* slot = dof == config::HEAVE   ? &idx.heave
                  : dof == config::PITCH ? &idx.pitch
                  : dof == config::ROLL  ? &idx.roll
                                         : nullptr;
      if (!slot)
        fail({{"bodies", b}, {"dofs", d}}, label + ".dofs", "DOF must be HEAVE, PITCH or ROLL");
      if (*slot >= 0)
        fail({{"bodies", b}, {"dofs", d}}, label + ".dofs", "duplicate DOF " + dof_suffix(dof));
      const double inertia = dof == config::HEAVE   ? body.mass_kg()
                             : dof == config::PITCH ? body.pitch_inertia_kg_m2()
                                                    : body.roll_inertia_kg_m2();
      const std::string inertia_field = dof == config::HEAVE   ? "mass_kg"
                                        : dof == config::PITCH ? "pitch_inertia_kg_m2"
                                                               : "roll_inertia_kg_m2";
      if (!(inertia > 0.0))
        fail({{"bodies", b}, {inertia_field, 0}}, label + "." + inertia_field,
             "is " + fmt_num(inertia) + " but the body has a " + dof_suffix(dof) +
                 " DOF: the mass matrix would be singular");
      *slot = static_cast<int>(diag_mass.size());
      diag_mass.push_back(inertia);
      sys.dof_names.push_back(body.name() + "." + dof_suffix(dof));
    }
    body_dofs.push_back(idx);
    model.total_mass_kg_ += body.mass_kg();
  }
  model.rigid_dofs_ = static_cast<int>(diag_mass.size());
}

void model_builder::add_flexible_body() {
  // ---- flexible floor body: elastic modal coordinates after the rigid DOFs ----
  // Each coordinate η has unit modal mass (shapes mass-normalised, φ = shape/√m), so it adds
  // M = 1, K = ω², C = 2ζω; springs reach it through φ at their mount node (point_gradient).
  floor_name = cfg.floor_body().empty() ? cfg.bodies(0).name() : cfg.floor_body();
  if (cfg.has_flexible_body()) {
    const auto& fx = cfg.flexible_body();
    const std::vector<std::pair<std::string, int>> at{{"flexible_body", 0}};
    namespace fs = std::filesystem;
    fs::path file(fx.modes_file());
    if (fx.modes_file().empty()) fail(at, "flexible_body.modes_file", "name the modes file");
    if (file.is_relative()) {
      const fs::path base = fs::path(where).has_parent_path() ? fs::path(where).parent_path()
                                                              : fs::path(config_dir()) / "vehicles";
      file = base / file;
    }
    const auto modes = fem::load_body_modes(file);
    model.modes_file_ = file.string();
    require_finite(fx.damping_ratio(), at, "flexible_body.damping_ratio");
    if (fx.damping_ratio() < 0.0 || fx.damping_ratio() >= 1.0)
      fail(at, "flexible_body.damping_ratio",
           "must lie in [0, 1), got " + fmt_num(fx.damping_ratio()));
    require_finite(fx.stiffness_proportional_damping_s(), at,
                   "flexible_body.stiffness_proportional_damping_s");
    if (fx.stiffness_proportional_damping_s() < 0.0)
      fail(at, "flexible_body.stiffness_proportional_damping_s",
           "must not be negative, got " + fmt_num(fx.stiffness_proportional_damping_s()));
    if (fx.mode_count() < 0 || fx.mode_count() > modes.modes_size())
      fail(at, "flexible_body.mode_count",
           std::to_string(fx.mode_count()) + " modes asked for, " + file.string() + " has " +
               std::to_string(modes.modes_size()));
    if (!body_index.count(floor_name))
      fail({{"floor_body", 0}}, "floor_body", "unknown body '" + floor_name + "'");
    const auto& fb = cfg.bodies(body_index.at(floor_name));
    const auto& fi = body_dofs[body_index.at(floor_name)];
    if (fi.heave < 0 || fi.pitch < 0 || fi.roll < 0)
      fail(at, "flexible_body",
           "the flexible body '" + floor_name + "' needs HEAVE, PITCH and ROLL");
    // The FE model's rigid-body inertia must be the body's, or its elastic modes would not be
    // orthogonal to the rigid motion this model gives the body.
    const double tol = fx.mass_tolerance() > 0.0 ? fx.mass_tolerance() : 0.01;
    for (const auto& [what, fe, rigid] :
         {std::tuple{"mass_kg", modes.mass_kg(), fb.mass_kg()},
          std::tuple{"pitch_inertia_kg_m2", modes.pitch_inertia_kg_m2(), fb.pitch_inertia_kg_m2()},
          std::tuple{"roll_inertia_kg_m2", modes.roll_inertia_kg_m2(), fb.roll_inertia_kg_m2()}})
      if (std::abs(fe - rigid) > tol * rigid)
        fail(at, "flexible_body",
             std::string("the FE model in ") + file.string() + " has " + what + " " + fmt_num(fe) +
                 ", body '" + floor_name + "' " + fmt_num(rigid) + " (tolerance " +
                 fmt_num(100 * tol) + " %)");
    for (const double c : {modes.cg_x_m() - fb.x_m(), modes.cg_y_m() - fb.y_m()})
      if (std::abs(c) > 0.05)
        fail(at, "flexible_body",
             "the FE model's centre of gravity in " + file.string() + " is " + fmt_num(c) +
                 " m from body '" + floor_name + "''s centre (more than 5 cm)");
    const int kept = fx.mode_count() > 0 ? fx.mode_count() : modes.modes_size();
    // The static correction complements exactly the modes it was computed after.
    const bool corrected = !fx.without_static_correction() && modes.residual_modes_size() > 0 &&
                           kept == modes.residual_after_modes();
    const int residual = corrected ? modes.residual_modes_size() : 0;
    for (const auto& node : modes.mount_nodes())
      model.mount_nodes_[node.name()] = {node.x_m(), node.y_m(),
                                         Eigen::VectorXd::Zero(kept + residual)};
    for (int i = 0; i < kept + residual; ++i) {
      const bool pseudo = i >= kept;
      const auto& m = pseudo ? modes.residual_modes(i - kept) : modes.modes(i);
      const double w = 2.0 * M_PI * m.frequency_hz();
      model.elastic_modes_.push_back(
          {m.number(), m.frequency_hz(), m.modal_mass_kg(),
           fx.damping_ratio() + 0.5 * fx.stiffness_proportional_damping_s() * w, w, pseudo});
      for (const auto& sh : m.shape())
        model.mount_nodes_.at(sh.node()).phi_z(i) = sh.uz_m() / std::sqrt(m.modal_mass_kg());
      diag_mass.push_back(1.0);
      sys.dof_names.push_back(floor_name + (pseudo ? ".static" + std::to_string(i - kept + 1)
                                                   : ".elastic" + std::to_string(i + 1)));
    }
  }
  n = static_cast<int>(diag_mass.size());
}

void model_builder::set_floor_body() {
  // ---- floor body ----
  model.floor_body_ = cfg.floor_body().empty() ? cfg.bodies(0).name() : cfg.floor_body();
  if (!body_index.count(model.floor_body_))
    fail({{"floor_body", 0}}, "floor_body", "unknown body '" + model.floor_body_ + "'");
  model.floor_body_index_ = body_index.at(model.floor_body_);
  {
    const auto& fb = cfg.bodies(model.floor_body_index_);
    const auto& idx = body_dofs[model.floor_body_index_];
    model.floor_heave_ = idx.heave;
    model.floor_pitch_ = idx.pitch;
    model.floor_roll_ = idx.roll;
    model.floor_ref_x_ = fb.x_m();
    model.floor_ref_y_ = fb.y_m();
  }
  if (cfg.has_floor()) {
    const auto& f = cfg.floor();
    for (double v : {f.x_min_m(), f.x_max_m(), f.y_min_m(), f.y_max_m()})
      require_finite(v, {{"floor", 0}}, "floor");
    model.floor_ = {f.x_min_m(), f.x_max_m(), f.y_min_m(), f.y_max_m()};
    if (!model.floor_.defined())
      fail({{"floor", 0}}, "floor", "outline needs x_min_m < x_max_m and y_min_m < y_max_m");
  }
}

void model_builder::add_contacts() {
  // ---- contacts ----
  for (int c = 0; c < cfg.contacts_size(); ++c) {
    const auto& contact = cfg.contacts(c);
    const std::string label = "contacts[" + std::to_string(c) + "] '" + contact.name() + "'";
    if (contact.name().empty()) fail({{"contacts", c}}, label, "a road contact needs a name");
    if (contact_index.count(contact.name()))
      fail({{"contacts", c}}, label, "duplicate contact name");
    require_finite(contact.x_m(), {{"contacts", c}, {"x_m", 0}}, label + ".x_m");
    require_finite(contact.y_m(), {{"contacts", c}, {"y_m", 0}}, label + ".y_m");
    contact_index[contact.name()] = c;
    model.contacts_.push_back({contact.name(), contact.x_m(), contact.y_m()});
  }
  nc = cfg.contacts_size();
}

// M, the modal coordinates' own K and C, and G, before the elements add theirs.
void model_builder::start_matrices() {
  sys.mass = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) sys.mass(i, i) = diag_mass[i];
  sys.stiffness = Eigen::MatrixXd::Zero(n, n);
  sys.damping = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t i = 0; i < model.elastic_modes_.size(); ++i) {
    const auto& em = model.elastic_modes_[i];
    const int d = model.rigid_dofs_ + static_cast<int>(i);
    sys.stiffness(d, d) = em.omega_rad_s * em.omega_rad_s;
    sys.damping(d, d) = 2.0 * em.damping_ratio * em.omega_rad_s;
  }
  sys.input = Eigen::MatrixXd::Zero(n, 2 * nc);
  for (const auto& c : model.contacts_) sys.input_names.push_back(c.name + ".z");
  for (const auto& c : model.contacts_) sys.input_names.push_back(c.name + ".zdot");
}

// Gradient of a body point's vertical displacement z − x·θ + y·φ (x, y from the body centre).
// On the flexible body, the point's mount node adds its modal displacement Σ φᵢ ηᵢ.
Eigen::VectorXd model_builder::point_gradient(int b, const config::BodyPoint& p,
                                              const std::vector<std::pair<std::string, int>>& at,
                                              const std::string& label) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  const auto& idx = body_dofs[b];
  const double rx = p.x_m() - cfg.bodies(b).x_m();
  const double ry = p.y_m() - cfg.bodies(b).y_m();
  if (idx.heave >= 0) g(idx.heave) += 1.0;
  if (idx.pitch >= 0) g(idx.pitch) += -rx;
  if (idx.roll >= 0) g(idx.roll) += ry;
  if (model.flexible() && cfg.bodies(b).name() == floor_name) {
    if (p.node().empty())
      fail(at, label + ".node",
           "a point on the flexible body '" + floor_name + "' must name its FE mount node (" +
               model.modes_file_ + ")");
    const auto it = model.mount_nodes_.find(p.node());
    if (it == model.mount_nodes_.end())
      fail(at, label + ".node", "'" + p.node() + "' is not a mount node of " + model.modes_file_);
    if (std::hypot(it->second.x_m - p.x_m(), it->second.y_m - p.y_m()) > 0.05)
      fail(at, label + ".node",
           "mount node '" + p.node() + "' lies at (" + fmt_num(it->second.x_m) + ", " +
               fmt_num(it->second.y_m) + "), more than 5 cm from the point (" + fmt_num(p.x_m()) +
               ", " + fmt_num(p.y_m()) + ")");
    g.segment(model.rigid_dofs_, it->second.phi_z.size()) += it->second.phi_z;
  } else if (!p.node().empty()) {
    fail(at, label + ".node", "body '" + cfg.bodies(b).name() + "' is rigid: it has no FE nodes");
  }
  return g;
}

void model_builder::add_elements() {
  // ---- elements ----
  std::vector<int> contact_use(nc, 0);
  for (int e = 0; e < cfg.elements_size(); ++e) {
    const auto& el = cfg.elements(e);
    const std::string label = "elements[" + std::to_string(e) + "] '" + el.name() + "'";
    const std::vector<std::pair<std::string, int>> at{{"elements", e}};
    require_finite(el.stiffness_n_per_m(), {{"elements", e}, {"stiffness_n_per_m", 0}},
                   label + ".stiffness_n_per_m");
    require_finite(el.damping_n_s_per_m(), {{"elements", e}, {"damping_n_s_per_m", 0}},
                   label + ".damping_n_s_per_m");
    if (el.stiffness_n_per_m() < 0.0)
      fail({{"elements", e}, {"stiffness_n_per_m", 0}}, label + ".stiffness_n_per_m",
           "must not be negative, got " + fmt_num(el.stiffness_n_per_m()));
    if (el.damping_n_s_per_m() < 0.0)
      fail({{"elements", e}, {"damping_n_s_per_m", 0}}, label + ".damping_n_s_per_m",
           "must not be negative, got " + fmt_num(el.damping_n_s_per_m()));
    if (el.stiffness_n_per_m() == 0.0 && el.damping_n_s_per_m() == 0.0)
      fail(at, label, "has neither stiffness nor damping");
    if (!el.has_upper()) fail(at, label + ".upper", "missing upper body point");
    const auto& up = el.upper();
    if (!body_index.count(up.body()))
      fail({{"elements", e}, {"upper", 0}, {"body", 0}}, label + ".upper.body",
           "unknown body '" + up.body() + "'");
    require_finite(up.x_m(), {{"elements", e}, {"upper", 0}}, label + ".upper.x_m");
    require_finite(up.y_m(), {{"elements", e}, {"upper", 0}}, label + ".upper.y_m");
    const int ub = body_index.at(up.body());
    Eigen::VectorXd g = point_gradient(ub, up, {{"elements", e}, {"upper", 0}}, label + ".upper");
    const double k = el.stiffness_n_per_m();
    const double c = el.damping_n_s_per_m();
    switch (el.lower_case()) {
      case config::Element::kLowerPoint: {
        const auto& lo = el.lower_point();
        if (!body_index.count(lo.body()))
          fail({{"elements", e}, {"lower_point", 0}, {"body", 0}}, label + ".lower_point.body",
               "unknown body '" + lo.body() + "'");
        if (lo.body() == up.body())
          fail({{"elements", e}, {"lower_point", 0}}, label + ".lower_point.body",
               "joins body '" + up.body() + "' to itself");
        require_finite(lo.x_m(), {{"elements", e}, {"lower_point", 0}}, label + ".lower_point.x_m");
        require_finite(lo.y_m(), {{"elements", e}, {"lower_point", 0}}, label + ".lower_point.y_m");
        g -= point_gradient(body_index.at(lo.body()), lo, {{"elements", e}, {"lower_point", 0}},
                            label + ".lower_point");
        break;
      }
      case config::Element::kRoadContact: {
        if (!contact_index.count(el.road_contact()))
          fail({{"elements", e}, {"road_contact", 0}}, label + ".road_contact",
               "unknown road contact '" + el.road_contact() + "'");
        const int j = contact_index.at(el.road_contact());
        ++contact_use[j];
        // Deflection w_upper − z_road: the road terms move to the right-hand side as inputs.
        sys.input.col(j) += k * g;
        sys.input.col(nc + j) += c * g;
        if (k > 0.0) road_springs.push_back({j, k, g, el.name()});
        if (k > 0.0 && (k < min_plausible_tyre_n_m || k > max_plausible_tyre_n_m))
          model.warnings_.push_back(label + ": tyre stiffness " + fmt_num(k) +
                                    " N/m is far from a real tyre (7.00R16: 0.4-0.8 MN/m)");
        break;
      }
      default:
        fail(at, label, "needs a lower end: lower_point or road_contact");
    }
    sys.stiffness += k * g * g.transpose();
    sys.damping += c * g * g.transpose();
  }
  for (int j = 0; j < nc; ++j)
    if (contact_use[j] == 0)
      model.warnings_.push_back("contacts[" + std::to_string(j) + "] '" + model.contacts_[j].name +
                                "': no element rests on it");
}

void model_builder::add_torsion_springs() {
  // ---- torsion springs on relative roll ----
  for (int t = 0; t < cfg.torsion_springs_size(); ++t) {
    const auto& ts = cfg.torsion_springs(t);
    const std::string label = "torsion_springs[" + std::to_string(t) + "] '" + ts.name() + "'";
    require_finite(ts.stiffness_n_m_per_rad(), {{"torsion_springs", t}},
                   label + ".stiffness_n_m_per_rad");
    require_finite(ts.damping_n_m_s_per_rad(), {{"torsion_springs", t}},
                   label + ".damping_n_m_s_per_rad");
    if (ts.stiffness_n_m_per_rad() < 0.0 || ts.damping_n_m_s_per_rad() < 0.0)
      fail({{"torsion_springs", t}}, label, "stiffness and damping must not be negative");
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    for (const auto& [body, sign, field] :
         {std::tuple{ts.body_a(), 1.0, "body_a"}, std::tuple{ts.body_b(), -1.0, "body_b"}}) {
      if (!body_index.count(body))
        fail({{"torsion_springs", t}, {field, 0}}, label + "." + field,
             "unknown body '" + body + "'");
      const int roll = body_dofs[body_index.at(body)].roll;
      if (roll < 0)
        fail({{"torsion_springs", t}, {field, 0}}, label + "." + field,
             "body '" + body + "' has no ROLL DOF");
      g(roll) += sign;
    }
    if (ts.body_a_roll_nodes_size() > 0) {
      // Local roll of the flexible body at the bar: (w_left − w_right) / (y_left − y_right); its
      // rigid part is the body's roll, so only the modal part is added here.
      const std::vector<std::pair<std::string, int>> at{{"torsion_springs", t}};
      if (ts.body_a() != floor_name || !model.flexible())
        fail(at, label + ".body_a_roll_nodes", "only a flexible body_a has roll nodes");
      if (ts.body_a_roll_nodes_size() != 2)
        fail(at, label + ".body_a_roll_nodes", "name two nodes: left, then right");
      std::vector<const vehicle_model::mount_node*> lr;
      for (const auto& name : ts.body_a_roll_nodes()) {
        const auto it = model.mount_nodes_.find(name);
        if (it == model.mount_nodes_.end())
          fail(at, label + ".body_a_roll_nodes",
               "'" + name + "' is not a mount node of " + model.modes_file_);
        lr.push_back(&it->second);
      }
      const double dy = lr[0]->y_m - lr[1]->y_m;
      if (!(dy > 0.1))
        fail(at, label + ".body_a_roll_nodes",
             "the left node must lie at least 0.1 m left of the right one");
      g.segment(model.rigid_dofs_, lr[0]->phi_z.size()) += (lr[0]->phi_z - lr[1]->phi_z) / dy;
    }
    if (ts.body_a() == ts.body_b())
      fail({{"torsion_springs", t}}, label, "joins body '" + ts.body_a() + "' to itself");
    sys.stiffness += ts.stiffness_n_m_per_rad() * g * g.transpose();
    sys.damping += ts.damping_n_m_s_per_rad() * g * g.transpose();
  }
}

void model_builder::warn_mirrored_pairs() {
  // ---- mirrored pairs that differ (a typo in one side is the usual cause) ----
  for (int i = 0; i < cfg.elements_size(); ++i) {
    for (int j = i + 1; j < cfg.elements_size(); ++j) {
      const auto& a = cfg.elements(i);
      const auto& b = cfg.elements(j);
      if (a.upper().body() != b.upper().body() || a.lower_case() != b.lower_case()) continue;
      if (std::abs(a.upper().x_m() - b.upper().x_m()) > 1e-6 || std::abs(a.upper().y_m()) < 1e-6 ||
          std::abs(a.upper().y_m() + b.upper().y_m()) > 1e-6)
        continue;
      auto differs = [](double p, double q) {
        return std::abs(p - q) > 0.01 * std::max(std::abs(p), std::abs(q));
      };
      if (differs(a.stiffness_n_per_m(), b.stiffness_n_per_m()) ||
          differs(a.damping_n_s_per_m(), b.damping_n_s_per_m()))
        model.warnings_.push_back(
            "elements '" + a.name() + "' and '" + b.name() + "' are mirror images but differ: k " +
            fmt_num(a.stiffness_n_per_m()) + " vs " + fmt_num(b.stiffness_n_per_m()) + " N/m, c " +
            fmt_num(a.damping_n_s_per_m()) + " vs " + fmt_num(b.damping_n_s_per_m()) + " N·s/m");
    }
  }
}

void model_builder::solve_static_equilibrium() {
  // ---- static equilibrium under gravity, road fixed ----
  require_finite(cfg.gravity_m_s2(), {{"gravity_m_s2", 0}}, "gravity_m_s2");
  if (cfg.gravity_m_s2() < 0.0) fail({{"gravity_m_s2", 0}}, "gravity_m_s2", "must not be negative");
  model.gravity_ = cfg.gravity_m_s2() > 0.0 ? cfg.gravity_m_s2() : 9.81;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
  for (int b = 0; b < cfg.bodies_size(); ++b)
    if (body_dofs[b].heave >= 0) f(body_dofs[b].heave) = -cfg.bodies(b).mass_kg() * model.gravity_;
  {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sys.stiffness);
    const double largest = eig.eigenvalues().cwiseAbs().maxCoeff();
    if (!(eig.eigenvalues().minCoeff() > 1e-12 * largest)) {
      // Name the DOF that moves most in the zero-stiffness direction.
      Eigen::Index worst = 0;
      eig.eigenvectors().col(0).cwiseAbs().maxCoeff(&worst);
      throw input_error(where, "stiffness matrix is singular: DOF '" + sys.dof_names[worst] +
                                   "' is not held by any spring (a free body floats away)");
    }
    model.static_q_ = sys.stiffness.ldlt().solve(f);
  }
  model.static_contact_n_ = Eigen::VectorXd::Zero(nc);
  for (const auto& rs : road_springs) {
    const double deflection = rs.g.dot(model.static_q_);  // negative when compressed
    model.static_contact_n_(rs.contact) += -rs.k * deflection;
    if (-deflection > max_plausible_tyre_deflection_m)
      model.warnings_.push_back("element '" + rs.name + "': static deflection " +
                                fmt_num(-deflection) + " m under gravity (tyre far too soft)");
  }
}

void model_builder::compute_axle_loads() {
  const double tolerance = cfg.axle_load_tolerance() > 0.0 ? cfg.axle_load_tolerance() : 0.02;
  for (int a = 0; a < cfg.axle_loads_size(); ++a) {
    const auto& al = cfg.axle_loads(a);
    axle_load load{al.name(), 0.0, al.load_kg()};
    if (al.contacts_size() == 0)
      fail({{"axle_loads", a}}, "axle_loads[" + std::to_string(a) + "]", "lists no contacts");
    for (const auto& c : al.contacts()) {
      if (!contact_index.count(c))
        fail({{"axle_loads", a}}, "axle_loads[" + std::to_string(a) + "].contacts",
             "unknown road contact '" + c + "'");
      load.computed_kg += model.static_contact_n_(contact_index.at(c)) / model.gravity_;
    }
    if (load.declared_kg > 0.0 &&
        std::abs(load.computed_kg - load.declared_kg) > tolerance * load.declared_kg)
      model.warnings_.push_back("axle '" + al.name() + "': static load " +
                                fmt_num(load.computed_kg) + " kg from the CG and masses, but " +
                                fmt_num(load.declared_kg) + " kg declared (tolerance " +
                                fmt_num(100 * tolerance) + " %)");
    model.axle_loads_.push_back(load);
  }
}

void model_builder::set_floor_height() {
  require_finite(cfg.floor_height_m(), {{"floor_height_m", 0}}, "floor_height_m");
  if (std::abs(cfg.floor_height_m()) > 5.0)
    fail({{"floor_height_m", 0}}, "floor_height_m",
         "the floor must lie within 5 m of the body's centre of gravity, got " +
             fmt_num(cfg.floor_height_m()) + " m");
  model.floor_height_m_ = cfg.floor_height_m();
}

void model_builder::set_included_occupant_mass() {
  // ---- occupant mass the body includes ----
  const double inc = cfg.included_occupant_mass_kg();
  require_finite(inc, {{"included_occupant_mass_kg", 0}}, "included_occupant_mass_kg");
  const double floor_mass = cfg.bodies(model.floor_body_index_).mass_kg();
  if (inc < 0.0 || inc >= floor_mass)
    fail({{"included_occupant_mass_kg", 0}}, "included_occupant_mass_kg",
         "must lie in [0, " + fmt_num(floor_mass) + ") kg (the floor body's mass), got " +
             fmt_num(inc));
  model.included_occupant_mass_kg_ = inc;
}

void model_builder::warn_implausible_masses() {
  // ---- mass plausibility ----
  if (cfg.gross_mass_kg() > 0.0) {
    const double gross = cfg.gross_mass_kg();
    const double sprung = cfg.bodies(model.floor_body_index_).mass_kg();
    if (model.total_mass_kg_ > gross * (1.0 + mass_tolerance) ||
        model.total_mass_kg_ < gross * (1.0 - mass_tolerance))
      model.warnings_.push_back("total body mass " + fmt_num(model.total_mass_kg_) +
                                " kg differs from the gross mass " + fmt_num(gross) + " kg");
    if (sprung >= gross * (1.0 - mass_tolerance) && cfg.bodies_size() > 1)
      model.warnings_.push_back("sprung mass of '" + model.floor_body_ + "' (" + fmt_num(sprung) +
                                " kg) equals the gross mass " + fmt_num(gross) +
                                " kg: the unsprung masses are counted twice");
  }
  if (cfg.overall_width_m() > 0.0)
    for (const auto& c : model.contacts_)
      if (std::abs(c.y_m) > 0.5 * cfg.overall_width_m())
        model.warnings_.push_back("contact '" + c.name + "' at y = " + fmt_num(c.y_m) +
                                  " m lies outside the vehicle width " +
                                  fmt_num(cfg.overall_width_m()) + " m");
}

void model_builder::warn_soft_modes() {
  // ---- modes ----
  for (const auto& m : model.modes()) {
    if (m.mode.undamped_frequency_hz < min_plausible_mode_hz)
      model.warnings_.push_back("mode at " + fmt_num(m.mode.undamped_frequency_hz) + " Hz (" +
                                m.dominant_dof + ") is below " + fmt_num(min_plausible_mode_hz) +
                                " Hz: no real suspension is that soft");
  }
}

}  // namespace detail

vehicle_model vehicle_model::from_config(const config::Vehicle& cfg, const std::string& where) {
  return from_config(cfg, where, "");
}

vehicle_model vehicle_model::from_config(const config::Vehicle& cfg, const std::string& where,
                                         const std::string& text) {
  detail::model_builder b(cfg, where, text);
  b.add_bodies();
  b.add_flexible_body();
  b.set_floor_body();
  b.add_contacts();
  b.start_matrices();
  b.add_elements();
  b.add_torsion_springs();
  b.warn_mirrored_pairs();
  b.solve_static_equilibrium();
  b.compute_axle_loads();
  b.set_floor_height();
  b.set_included_occupant_mass();
  b.warn_implausible_masses();
  b.warn_soft_modes();
  return std::move(b.model);
}

std::vector<named_mode> vehicle_model::modes() const {
  std::vector<named_mode> out;
  for (auto& m : linear::modal_analysis(system_)) {
    // The DOF with the largest share of the mode's kinetic energy, M_ii |shape_i|²: DOFs of
    // different units (m, rad, modal coordinates) compare by energy, not by amplitude.
    Eigen::Index i = 0;
    (m.shape.cwiseAbs2().array() * system_.mass.diagonal().array()).maxCoeff(&i);
    out.push_back({m, system_.dof_names.at(static_cast<std::size_t>(i))});
  }
  return out;
}

std::vector<sprung_frequency_check> vehicle_model::sprung_frequency_checks() const {
  std::vector<sprung_frequency_check> out;
  const std::string prefix = floor_body_ + ".";
  const std::string elastic = floor_body_ + ".elastic";
  for (const auto& m : modes())
    if (m.dominant_dof.rfind(prefix, 0) == 0 && m.dominant_dof.rfind(elastic, 0) != 0 &&
        m.dominant_dof.rfind(floor_body_ + ".static", 0) != 0)
      out.push_back({m.dominant_dof, m.mode.undamped_frequency_hz,
                     m.mode.undamped_frequency_hz <= qcvn_09_sprung_limit_hz});
  return out;
}

Eigen::MatrixXcd vehicle_model::frequency_response(double omega_rad_s) const {
  return linear::frequency_response(system_, omega_rad_s);
}

vehicle_model vehicle_model::load(const std::string& preset_name_or_path) {
  namespace fs = std::filesystem;
  fs::path path(preset_name_or_path);
  const bool is_path = preset_name_or_path.find('/') != std::string::npos ||
                       path.extension() == ".textproto" || path.extension() == ".json" ||
                       path.extension() == ".pbtxt" || path.extension() == ".txtpb";
  if (!is_path) path = fs::path(config_dir()) / "vehicles" / (preset_name_or_path + ".textproto");
  if (!fs::exists(path)) {
    std::ostringstream message;
    message << "no such vehicle preset or file (presets:";
    const fs::path dir = fs::path(config_dir()) / "vehicles";
    if (fs::is_directory(dir))
      for (const auto& entry : fs::directory_iterator(dir))
        if (entry.path().extension() == ".textproto")
          message << ' ' << entry.path().stem().string();
    message << ')';
    throw input_error(path.string(), message.str());
  }
  config::Vehicle cfg;
  common::load_config(path, cfg);
  const std::string text = path.extension() == ".json" ? "" : common::read_text_file(path);
  return from_config(cfg, path.string(), text);
}

void vehicle_model::check_mounts(const std::vector<seat_mount>& mounts) const {
  for (std::size_t i = 0; i < mounts.size(); ++i) {
    const auto& m = mounts[i];
    const std::string where = m.where.empty() ? "seat mount" : m.where;
    if (!std::isfinite(m.x_m) || !std::isfinite(m.y_m))
      throw input_error(where, "seat '" + m.id + "': coordinates must be finite");
    if (floor_.defined() && !floor_.contains(m.x_m, m.y_m))
      throw input_error(where, "seat '" + m.id + "' at (" + fmt_num(m.x_m) + ", " + fmt_num(m.y_m) +
                                   ") m is outside the floor of vehicle '" + name_ + "' (x " +
                                   fmt_num(floor_.x_min_m) + ".." + fmt_num(floor_.x_max_m) +
                                   ", y " + fmt_num(floor_.y_min_m) + ".." +
                                   fmt_num(floor_.y_max_m) + ")");
    if (flexible()) (void)mount_gradient(m);
  }
}

Eigen::VectorXd vehicle_model::floor_point_gradient(double x_m, double y_m) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(system_.dofs());
  if (floor_heave_ >= 0) g(floor_heave_) = 1.0;
  if (floor_pitch_ >= 0) g(floor_pitch_) = -(x_m - floor_ref_x_);
  if (floor_roll_ >= 0) g(floor_roll_) = y_m - floor_ref_y_;
  return g;
}

Eigen::VectorXd vehicle_model::mount_gradient(const seat_mount& mount) const {
  Eigen::VectorXd g = floor_point_gradient(mount.x_m, mount.y_m);
  if (!flexible()) return g;
  const std::string where = mount.where.empty() ? "seat mount" : mount.where;
  const auto it = mount_nodes_.find(mount.id);
  if (it == mount_nodes_.end())
    throw input_error(where, "seat '" + mount.id + "': vehicle '" + name_ +
                                 "' has a flexible body, and its modes file " + modes_file_ +
                                 " has no mount node named after this seat");
  if (std::hypot(it->second.x_m - mount.x_m, it->second.y_m - mount.y_m) > 0.05)
    throw input_error(where, "seat '" + mount.id + "' at (" + fmt_num(mount.x_m) + ", " +
                                 fmt_num(mount.y_m) + ") m, but its mount node in " + modes_file_ +
                                 " lies at (" + fmt_num(it->second.x_m) + ", " +
                                 fmt_num(it->second.y_m) + ") m (more than 5 cm away)");
  g.segment(rigid_dofs_, it->second.phi_z.size()) += it->second.phi_z;
  return g;
}

linear::second_order_system vehicle_model::with_seat_forces(
    const std::vector<seat_mount>& mounts, const std::vector<double>& coupled_mass_kg) const {
  check_mounts(mounts);
  if (!coupled_mass_kg.empty() && coupled_mass_kg.size() != mounts.size())
    throw std::invalid_argument("with_seat_forces: " + std::to_string(coupled_mass_kg.size()) +
                                " coupled masses for " + std::to_string(mounts.size()) + " mounts");
  linear::second_order_system sys = system_;
  if (included_occupant_mass_kg_ > 0.0 && !coupled_mass_kg.empty()) {
    double coupled = 0.0;
    for (const double m : coupled_mass_kg) coupled += m;
    if (coupled > included_occupant_mass_kg_ * (1.0 + 1e-12))
      throw common::input_error(
          "vehicle '" + name_ + "'",
          "the " + std::to_string(mounts.size()) + " coupled occupant models weigh " +
              fmt_num(coupled) + " kg, more than the " + fmt_num(included_occupant_mass_kg_) +
              " kg of occupants its body includes (included_occupant_mass_kg)");
    for (std::size_t i = 0; i < mounts.size(); ++i) {
      const Eigen::VectorXd g = mount_gradient(mounts[i]);
      sys.mass -= coupled_mass_kg[i] * g * g.transpose();
    }
  }
  const int m0 = system_.inputs();
  sys.input.conservativeResize(Eigen::NoChange, m0 + static_cast<int>(mounts.size()));
  for (std::size_t i = 0; i < mounts.size(); ++i) {
    // Generalized force of a vertical point force F: Q = F ∂w/∂q.
    sys.input.col(m0 + static_cast<int>(i)) = mount_gradient(mounts[i]);
    sys.input_names.push_back(mounts[i].id + ".seat_force");
  }
  return sys;
}

linear::output_map vehicle_model::floor_motion_outputs(
    const std::vector<seat_mount>& mounts, const linear::second_order_system& sys) const {
  check_mounts(mounts);
  const int n = sys.dofs();
  if (n != system_.dofs())
    throw std::invalid_argument("floor_motion_outputs: system has " + std::to_string(n) +
                                " DOFs, the vehicle " + std::to_string(system_.dofs()));
  const linear::output_map acc = linear::acceleration_outputs(sys);
  const int rows = 3 * static_cast<int>(mounts.size());
  linear::output_map out;
  out.c = Eigen::MatrixXd::Zero(rows, 2 * n);
  out.d = Eigen::MatrixXd::Zero(rows, sys.inputs());
  for (std::size_t i = 0; i < mounts.size(); ++i) {
    const int r = 3 * static_cast<int>(i);
    const Eigen::VectorXd g = mount_gradient(mounts[i]);
    out.c.block(r, 0, 1, n) = g.transpose();
    out.c.block(r + 1, n, 1, n) = g.transpose();
    out.c.row(r + 2) = g.transpose() * acc.c;
    out.d.row(r + 2) = g.transpose() * acc.d;
    out.names.push_back(mounts[i].id + ".z");
    out.names.push_back(mounts[i].id + ".zdot");
    out.names.push_back(mounts[i].id + ".zddot");
  }
  // Horizontal floor acceleration as a floor-fixed accelerometer reads it. A point at height h
  // above the CG moves fore-aft by h·θ and sideways by −h·φ; the accelerometer's x axis tilted
  // by θ sees −g·θ of gravity, its y axis tilted by φ sees +g·φ (small angles).
  const int m = static_cast<int>(mounts.size());
  out.c.conservativeResize(rows + 2 * m, Eigen::NoChange);
  out.d.conservativeResize(rows + 2 * m, Eigen::NoChange);
  out.c.bottomRows(2 * m).setZero();
  out.d.bottomRows(2 * m).setZero();
  const double h = floor_height_m_, g = gravity_;
  for (int i = 0; i < m; ++i) {
    const int r = rows + 2 * i;
    if (floor_pitch_ >= 0) {
      out.c.row(r) = h * acc.c.row(floor_pitch_);
      out.d.row(r) = h * acc.d.row(floor_pitch_);
      out.c(r, floor_pitch_) -= g;
    }
    if (floor_roll_ >= 0) {
      out.c.row(r + 1) = -h * acc.c.row(floor_roll_);
      out.d.row(r + 1) = -h * acc.d.row(floor_roll_);
      out.c(r + 1, floor_roll_) += g;
    }
    out.names.push_back(mounts[static_cast<std::size_t>(i)].id + ".xddot");
    out.names.push_back(mounts[static_cast<std::size_t>(i)].id + ".yddot");
  }
  return out;
}

}  // namespace busride::vehicle
