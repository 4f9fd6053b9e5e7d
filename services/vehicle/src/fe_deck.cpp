#include <map>
#include <sstream>
#include <utility>

#include "busride/vehicle/fe_body.hpp"
#include "fe_common.hpp"

namespace busride::vehicle::fem {

using detail::num;
using detail::position;

deck model_deck(const config::FeBody& body, double structural_damping, double modulus_factor) {
  deck out;
  std::ostringstream s;
  s << "** busride: FE body '" << body.name() << "' (B32R beams, lumped masses)\n*NODE\n";
  std::map<std::string, Eigen::Vector3d> at;
  int next = 0;
  for (const auto& n : body.nodes()) {
    out.node_number[n.name()] = ++next;
    at[n.name()] = position(n);
    s << next << ", " << num(n.x_m()) << ", " << num(n.y_m()) << ", " << num(n.z_m()) << "\n";
  }
  // Members: interior and midside nodes, then the elements grouped by (section, normal).
  struct element {
    int a, mid, b;
  };
  std::map<std::pair<std::string, std::string>, std::vector<element>> groups;
  std::map<std::pair<std::string, std::string>, Eigen::Vector3d> group_normal;
  std::ostringstream extra;
  for (const auto& m : body.members()) {
    const Eigen::Vector3d a = at.at(m.from()), b = at.at(m.to());
    const int ne = m.elements() > 0 ? m.elements() : 2;
    Eigen::Vector3d nrm = m.normal_size() == 3
                              ? Eigen::Vector3d(m.normal(0), m.normal(1), m.normal(2))
                              : Eigen::Vector3d(0, 0, 1);
    if (m.normal_size() != 3 && nrm.cross((b - a).normalized()).norm() < 1e-3)
      nrm = Eigen::Vector3d(1, 0, 0);
    std::vector<int> line{out.node_number.at(m.from())};
    for (int i = 1; i < 2 * ne; ++i) {
      const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(i) / (2 * ne));
      line.push_back(++next);
      extra << next << ", " << num(p.x()) << ", " << num(p.y()) << ", " << num(p.z()) << "\n";
    }
    line.push_back(out.node_number.at(m.to()));
    std::ostringstream key;
    key.precision(9);
    key << nrm.x() << "," << nrm.y() << "," << nrm.z();
    const auto k = std::make_pair(m.section(), key.str());
    group_normal[k] = nrm;
    for (int e = 0; e < ne; ++e)
      groups[k].push_back({line[2 * e], line[2 * e + 1], line[2 * e + 2]});
  }
  s << extra.str();
  out.nodes = next;
  int element_number = 0, group_number = 0;
  std::map<std::string, const config::FeSection*> section;
  for (const auto& sec : body.sections()) section[sec.name()] = &sec;
  std::ostringstream sections;
  for (const auto& [key, elements] : groups) {
    // Appended, not "B" + ...: GCC 12 warns (-Wrestrict, falsely) on that once inlined here.
    std::string set = "B";
    set += std::to_string(++group_number);
    s << "*ELEMENT, TYPE=B32R, ELSET=" << set << "\n";
    for (const auto& e : elements)
      s << ++element_number << ", " << e.a << ", " << e.mid << ", " << e.b << "\n";
    const auto& sec = *section.at(key.first);
    const auto& nrm = group_normal.at(key);
    sections << "** section " << sec.name() << "\n*BEAM SECTION, ELSET=" << set
             << ", MATERIAL=" << sec.material()
             << ", SECTION=" << (sec.shape() == config::FeSection::BOX ? "BOX" : "RECT") << "\n"
             << num(sec.height_m()) << ", " << num(sec.width_m());
    if (sec.shape() == config::FeSection::BOX)
      for (int i = 0; i < 4; ++i) sections << ", " << num(sec.wall_m());
    sections << "\n" << num(nrm.x()) << ", " << num(nrm.y()) << ", " << num(nrm.z()) << "\n";
  }
  int mass_number = 0;
  for (const auto& l : body.lumped_masses()) {
    if (l.mass_kg() <= 0) continue;
    std::string set = "M";
    set += std::to_string(++mass_number);
    s << "*ELEMENT, TYPE=MASS, ELSET=" << set << "\n"
      << ++element_number << ", " << out.node_number.at(l.node()) << "\n*MASS, ELSET=" << set
      << "\n"
      << num(l.mass_kg()) << "\n";
  }
  out.elements = element_number;
  for (const auto& m : body.materials())
    s << "*MATERIAL, NAME=" << m.name() << "\n*ELASTIC\n"
      << num(modulus_factor * m.youngs_modulus_pa()) << ", " << num(m.poisson_ratio())
      << "\n*DENSITY\n"
      << num(m.density_kg_m3()) << "\n"
      << (structural_damping > 0 ? "*DAMPING, STRUCTURAL=" + num(structural_damping) + "\n" : "");
  s << sections.str();
  s << "*NSET, NSET=MOUNTS\n";
  for (const auto& m : body.mount_nodes()) s << out.node_number.at(m) << "\n";
  out.text = s.str();
  return out;
}

deck frequency_deck(const config::FeBody& body, int frequencies) {
  deck d = model_deck(body);
  d.text += "*STEP\n*FREQUENCY\n" + std::to_string(frequencies) +
            "\n*NODE PRINT, NSET=MOUNTS\nU\n*END STEP\n";
  return d;
}
}  // namespace busride::vehicle::fem
