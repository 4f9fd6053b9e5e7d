#include "busride/vehicle/fe_body.hpp"

#include <cmath>
#include <set>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/vehicle/config_dir.hpp"
#include "fe_common.hpp"

namespace busride::vehicle::fem {
namespace {

using common::input_error;
namespace fs = std::filesystem;
using detail::position;

double section_area(const config::FeSection& s) {
  if (s.shape() == config::FeSection::RECT) return s.height_m() * s.width_m();
  const double h = s.height_m(), w = s.width_m(), t = s.wall_m();
  return h * w - (h - 2 * t) * (w - 2 * t);
}

}  // namespace

void validate_fe_body(const config::FeBody& body, const std::string& where) {
  auto fail = [&](const std::string& field, const std::string& what) {
    throw input_error(where, field + ": " + what);
  };
  std::set<std::string> materials, sections, nodes;
  for (const auto& m : body.materials()) {
    if (!materials.insert(m.name()).second) fail("materials '" + m.name() + "'", "duplicate");
    if (!(m.youngs_modulus_pa() > 0) || !(m.density_kg_m3() >= 0) || !(m.poisson_ratio() > -1) ||
        !(m.poisson_ratio() < 0.5))
      fail("materials '" + m.name() + "'",
           "needs youngs_modulus_pa > 0, density_kg_m3 >= 0 and -1 < poisson_ratio < 0.5");
  }
  for (const auto& s : body.sections()) {
    const std::string label = "sections '" + s.name() + "'";
    if (!sections.insert(s.name()).second) fail(label, "duplicate");
    if (!materials.count(s.material())) fail(label, "unknown material '" + s.material() + "'");
    if (!(s.height_m() > 0) || !(s.width_m() > 0)) fail(label, "height_m and width_m must be > 0");
    if (s.shape() == config::FeSection::BOX &&
        !(s.wall_m() > 0 && 2 * s.wall_m() < std::min(s.height_m(), s.width_m())))
      fail(label, "a BOX needs 0 < wall_m < half its height and width");
    if (s.shape() == config::FeSection::SHAPE_UNSPECIFIED) fail(label, "shape must be RECT or BOX");
  }
  for (const auto& n : body.nodes()) {
    if (n.name().empty()) fail("nodes", "a node needs a name");
    if (!nodes.insert(n.name()).second) fail("nodes '" + n.name() + "'", "duplicate name");
    if (!position(n).allFinite()) fail("nodes '" + n.name() + "'", "coordinates must be finite");
  }
  std::map<std::string, Eigen::Vector3d> at;
  for (const auto& n : body.nodes()) at[n.name()] = position(n);
  if (body.members_size() == 0) fail("members", "an FE body needs at least one member");
  for (const auto& m : body.members()) {
    const std::string label = "members '" + m.name() + "'";
    if (!sections.count(m.section())) fail(label, "unknown section '" + m.section() + "'");
    if (!at.count(m.from())) fail(label, "unknown node '" + m.from() + "'");
    if (!at.count(m.to())) fail(label, "unknown node '" + m.to() + "'");
    const Eigen::Vector3d d = at[m.to()] - at[m.from()];
    if (d.norm() < 1e-6) fail(label, "joins a node to itself");
    if (m.elements() < 0) fail(label, "elements must not be negative");
    if (m.normal_size() != 0 && m.normal_size() != 3) fail(label, "normal needs 3 components");
    if (m.normal_size() == 3) {
      const Eigen::Vector3d nrm(m.normal(0), m.normal(1), m.normal(2));
      if (nrm.norm() < 1e-9 || nrm.normalized().cross(d.normalized()).norm() < 1e-3)
        fail(label, "normal must not be zero or parallel to the member");
    }
  }
  for (const auto& l : body.lumped_masses()) {
    if (!at.count(l.node())) fail("lumped_masses", "unknown node '" + l.node() + "'");
    if (!(l.mass_kg() >= 0) || !std::isfinite(l.mass_kg()))
      fail("lumped_masses '" + l.node() + "'", "mass_kg must be finite and >= 0");
  }
  std::set<std::string> mounts;
  for (const auto& m : body.mount_nodes()) {
    if (!at.count(m)) fail("mount_nodes", "unknown node '" + m + "'");
    if (!mounts.insert(m).second) fail("mount_nodes", "'" + m + "' listed twice");
  }
  if (body.mount_nodes_size() == 0) fail("mount_nodes", "name at least one mount node");
  if (body.elastic_modes() < 0) fail("elastic_modes", "must not be negative");
}

config::FeBody load_fe_body(const std::string& name_or_path) {
  fs::path path(name_or_path);
  if (name_or_path.find('/') == std::string::npos && path.extension().empty())
    path = fs::path(config_dir()) / "vehicles" / "fe" / (name_or_path + ".textproto");
  if (!fs::exists(path))
    throw input_error(path.string(), "no such FE body file (presets: configs/vehicles/fe/)");
  config::FeBody body;
  common::load_config(path, body);
  validate_fe_body(body, path.string());
  return body;
}

mass_properties compute_mass_properties(const config::FeBody& body) {
  std::map<std::string, Eigen::Vector3d> at;
  for (const auto& n : body.nodes()) at[n.name()] = position(n);
  std::map<std::string, double> density;
  for (const auto& m : body.materials()) density[m.name()] = m.density_kg_m3();
  std::map<std::string, double> mass_per_m;
  for (const auto& s : body.sections())
    mass_per_m[s.name()] = density.at(s.material()) * section_area(s);
  struct rod {
    double m;
    Eigen::Vector3d c, d;
  };
  std::vector<rod> parts;
  for (const auto& m : body.members()) {
    const Eigen::Vector3d a = at.at(m.from()), b = at.at(m.to());
    parts.push_back({mass_per_m.at(m.section()) * (b - a).norm(), 0.5 * (a + b), b - a});
  }
  for (const auto& l : body.lumped_masses())
    parts.push_back({l.mass_kg(), at.at(l.node()), Eigen::Vector3d::Zero()});
  mass_properties p;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const auto& r : parts) {
    p.mass_kg += r.m;
    moment += r.m * r.c;
  }
  const Eigen::Vector3d cg = moment / p.mass_kg;
  p.cg_x_m = cg.x();
  p.cg_y_m = cg.y();
  p.cg_z_m = cg.z();
  for (const auto& r : parts) {
    const Eigen::Vector3d q = r.c - cg;
    p.pitch_inertia_kg_m2 +=
        r.m * (q.x() * q.x() + q.z() * q.z()) + r.m * (r.d.x() * r.d.x() + r.d.z() * r.d.z()) / 12;
    p.roll_inertia_kg_m2 +=
        r.m * (q.y() * q.y() + q.z() * q.z()) + r.m * (r.d.y() * r.d.y() + r.d.z() * r.d.z()) / 12;
  }
  return p;
}
}  // namespace busride::vehicle::fem
