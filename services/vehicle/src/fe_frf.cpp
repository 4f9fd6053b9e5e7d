#include "busride/vehicle/fe_frf.hpp"

#include <Eigen/UmfPackSupport>

#include <cmath>
#include <sstream>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/vehicle/config_dir.hpp"
#include "ccx_matrices.hpp"
#include "fe_common.hpp"

namespace busride::vehicle::fem {

using common::input_error;
namespace fs = std::filesystem;
using detail::assemble_matrices;
using detail::num;
using detail::position;
using detail::sparse_of;
using detail::stored_matrices;
using detail::vertical_rows;

Eigen::MatrixXcd floor_acceleration_frf(const vehicle_model& model,
                                        const std::vector<seat_mount>& mounts,
                                        const std::string& contact,
                                        const std::vector<double>& frequency_hz) {
  int c = -1;
  for (std::size_t i = 0; i < model.contacts().size(); ++i)
    if (model.contacts()[i].name == contact) c = static_cast<int>(i);
  if (c < 0)
    throw input_error("vehicle '" + model.name() + "'", "no road contact '" + contact + "'");
  const int nc = static_cast<int>(model.contacts().size());
  std::vector<Eigen::VectorXd> g;
  for (const auto& m : mounts) g.push_back(model.mount_gradient(m));
  Eigen::MatrixXcd out(static_cast<int>(frequency_hz.size()), static_cast<int>(mounts.size()));
  for (std::size_t k = 0; k < frequency_hz.size(); ++k) {
    const double w = 2.0 * M_PI * frequency_hz[k];
    const Eigen::MatrixXcd h = model.frequency_response(w);
    const Eigen::VectorXcd q = h.col(c) + std::complex<double>(0.0, w) * h.col(nc + c);
    for (std::size_t i = 0; i < mounts.size(); ++i)
      out(static_cast<int>(k), static_cast<int>(i)) =
          -w * w * g[i].cast<std::complex<double>>().dot(q);
  }
  return out;
}

namespace {

// The vehicle of `cfg` with the FE body `body` as one ccx model (nodes, elements, sections,
// boundaries, NSET SEATS), without steps: see calculix_floor_acceleration_frf.
struct deck_variant {
  double structural_damping = 0;   // loss factor of the body's materials
  double modulus_factor = 1;       // the body's Young's moduli times this
  double dashpots_as_springs = 0;  // > 0: each dashpot a spring of this times c; < 0: none
};
struct vehicle_deck {
  std::string text;
  std::map<int, double> load;  // node -> vertical tyre force of a unit road displacement
  std::vector<int> seat_numbers;
  double damping_over_stiffness = 0;  // of the tyres on the contact
};
vehicle_deck build_vehicle_deck(const config::FeBody& body, const config::Vehicle& cfg,
                                const std::string& where, const std::string& contact,
                                const std::vector<std::string>& seat_nodes,
                                const deck_variant& variant) {
  validate_fe_body(body, "FE body '" + body.name() + "'");
  if (!cfg.has_flexible_body())
    throw input_error(where, "flexible_body: the preset's body is rigid; nothing to compare");
  const std::string floor = cfg.floor_body().empty() ? cfg.bodies(0).name() : cfg.floor_body();
  const deck d = model_deck(body, variant.structural_damping, variant.modulus_factor);
  std::map<std::string, Eigen::Vector3d> at;
  double z_min = 1e300;
  for (const auto& n : body.nodes()) {
    at[n.name()] = position(n);
    z_min = std::min(z_min, n.z_m());
  }
  const double z_rigid = z_min - 0.2, z_road = z_rigid - 0.3, z_rocker = z_rigid + 0.1;
  // No *EQUATION (ccx 2.20 stops with "add_bo_st: coefficient should be 0" when MPCs meet
  // B32R beams): each rigid body is a stiff, almost massless beam along y with its mass at
  // ±√(I/m), so every point on it moves z + (y − y_b)·φ; nodes move vertically only.
  int next_node = d.nodes, next_element = d.elements;
  std::ostringstream nodes, elements, boundaries, props;
  auto add_node = [&](double x, double y, double z) {
    nodes << ++next_node << ", " << num(x) << ", " << num(y) << ", " << num(z) << "\n";
    return next_node;
  };
  auto spring_and_dashpot = [&](int upper, int lower, double k, double c,
                                const std::string& label) {
    if (k != 0) {
      // Appended, not "K" + ...: GCC 12 warns (-Wrestrict, falsely) on that once inlined here.
      std::string set = "K";
      set += std::to_string(next_element + 1);
      elements << "** " << label << "\n*ELEMENT, TYPE=SPRINGA, ELSET=" << set << "\n"
               << ++next_element << ", " << upper << ", " << lower << "\n";
      props << "*SPRING, ELSET=" << set << "\n" << num(k) << "\n";
    }
    if (c > 0 && variant.dashpots_as_springs >= 0) {  // < 0: left out
      const bool as_spring = variant.dashpots_as_springs > 0;
      std::string set = "C";
      set += std::to_string(next_element + 1);
      elements << "*ELEMENT, TYPE=" << (as_spring ? "SPRINGA" : "DASHPOTA") << ", ELSET=" << set
               << "\n"
               << ++next_element << ", " << upper << ", " << lower << "\n";
      props << (as_spring ? "*SPRING" : "*DASHPOT") << ", ELSET=" << set << "\n"
            << num(as_spring ? variant.dashpots_as_springs * c : c) << "\n";
    }
  };
  struct beam_line {  // a stiff beam along y at (x, z): node per y
    double x = 0, z = 0;
    std::map<long, int> node;  // y in 0.1 mm -> node
  };
  auto key_of = [](double y) { return std::lround(y * 1e4); };
  // Nodes of a stiff beam are held in x and y, except those carrying a *MASS (ccx 2.20 fails
  // in add_bo_st on a mass at a held node; the beam's other nodes hold it anyway).
  auto node_on = [&](beam_line& line, double y, bool held = true) {
    const long k = key_of(y);
    if (!line.node.count(k)) {
      line.node[k] = add_node(line.x, y, line.z);
      if (held) boundaries << line.node[k] << ", 1, 2\n";
    }
    return line.node[k];
  };
  std::vector<std::pair<std::string, beam_line*>> lines;
  std::map<std::string, beam_line> rigids;
  std::map<std::string, beam_line> rockers;  // per torsion spring
  for (const auto& b : cfg.bodies()) {
    if (b.name() == floor) continue;
    bool heave = false, roll = false, pitch = false;
    for (const auto dof : b.dofs()) {
      heave |= dof == config::HEAVE;
      roll |= dof == config::ROLL;
      pitch |= dof == config::PITCH;
    }
    if (!heave || !roll || pitch)
      throw input_error(where, "body '" + b.name() +
                                   "': the CalculiX model takes rigid bodies with HEAVE and ROLL "
                                   "(axles) only");
    auto& line = rigids[b.name()];
    line.x = b.x_m();
    line.z = z_rigid;
    const double r = std::sqrt(b.roll_inertia_kg_m2() / b.mass_kg());
    for (const double y : {b.y_m() + r, b.y_m() - r}) {
      const int node = node_on(line, y, false);
      const std::string set = "RM" + std::to_string(node);
      elements << "*ELEMENT, TYPE=MASS, ELSET=" << set << "\n"
               << ++next_element << ", " << node << "\n";
      props << "*MASS, ELSET=" << set << "\n" << num(0.5 * b.mass_kg()) << "\n";
    }
    node_on(line, b.y_m());
  }
  auto rigid_node = [&](const config::BodyPoint& p, double x_expected, const std::string& label) {
    const auto it = rigids.find(p.body());
    if (it == rigids.end()) throw input_error(where, label + ": unknown body '" + p.body() + "'");
    if (std::abs(x_expected - it->second.x) > 1e-6)
      throw input_error(where, label + ": the CalculiX model needs its end on '" + p.body() +
                                   "' at the body's x = " + num(it->second.x));
    return node_on(it->second, p.y_m());
  };
  auto fe_node = [&](const config::BodyPoint& p, const std::string& label) {
    if (p.node().empty()) throw input_error(where, label + ": names no FE node");
    if (!d.node_number.count(p.node()))
      throw input_error(where,
                        label + ": FE body '" + body.name() + "' has no node '" + p.node() + "'");
    return p.node();
  };
  std::map<int, double> load;  // node -> vertical force of a unit road displacement, k-weighted
  double damping_over_stiffness = -1;
  for (const auto& e : cfg.elements()) {
    const std::string label = "element '" + e.name() + "'";
    const auto& up = e.upper();
    int upper = 0;
    double ex = up.x_m(), ey = up.y_m();
    if (up.body() == floor) {
      const std::string n = fe_node(up, label + ".upper");
      upper = d.node_number.at(n);
      ex = at.at(n).x();
      ey = at.at(n).y();
      if (e.lower_case() != config::Element::kLowerPoint)
        throw input_error(where, label + ": a tyre on the flexible body");
      const auto& lo = e.lower_point();
      if (lo.body() == floor)
        throw input_error(where, label + ": joins the flexible body to itself");
      if (std::abs(lo.y_m() - ey) > 1e-6)
        throw input_error(where, label + ": the CalculiX model needs the lower end below the node");
      spring_and_dashpot(upper, rigid_node(lo, ex, label + ".lower_point"), e.stiffness_n_per_m(),
                         e.damping_n_s_per_m(), label);
      continue;
    }
    upper = rigid_node(up, rigids.count(up.body()) ? rigids.at(up.body()).x : ex, label + ".upper");
    if (e.lower_case() != config::Element::kRoadContact)
      throw input_error(where, label + ": the CalculiX model joins rigid bodies to the road only");
    const int road = add_node(rigids.at(up.body()).x, ey, z_road);
    boundaries << road << ", 1, 3\n";
    spring_and_dashpot(upper, road, e.stiffness_n_per_m(), e.damping_n_s_per_m(), label);
    if (e.road_contact() == contact) {
      load[upper] += e.stiffness_n_per_m();
      const double ratio = e.damping_n_s_per_m() / e.stiffness_n_per_m();
      if (damping_over_stiffness >= 0 && std::abs(ratio - damping_over_stiffness) > 1e-12 * ratio)
        throw input_error(where, label + ": the tyres on contact '" + contact +
                                     "' differ in damping over stiffness");
      damping_over_stiffness = ratio;
    }
  }
  if (load.empty()) throw input_error(where, "no tyre stands on road contact '" + contact + "'");
  // Anti-roll bar k_t on the relative roll of the body (between its nodes L and R, 2s apart) and
  // the axle: a rocker beam tied stiffly under L and R carries the body's local heave and roll;
  // springs k = k_t / (2 s²) from the rocker's ends to the axle give k·H² + ½ k_t Δφ² (H: the
  // rocker's heave over the axle's), and a spring of −2k between their centres removes k·H².
  constexpr double tie_n_per_m = 1e10;
  for (const auto& t : cfg.torsion_springs()) {
    const std::string label = "torsion spring '" + t.name() + "'";
    if (t.body_a() != floor || t.body_a_roll_nodes_size() != 2 || !rigids.count(t.body_b()))
      throw input_error(where, label +
                                   ": the CalculiX model takes anti-roll bars from the "
                                   "flexible body (body_a, with two roll nodes) to an axle");
    const std::string ln = t.body_a_roll_nodes(0), rn = t.body_a_roll_nodes(1);
    for (const auto& n : {ln, rn})
      if (!d.node_number.count(n)) throw input_error(where, label + ": no FE node '" + n + "'");
    auto& axle = rigids.at(t.body_b());
    const double yl = at.at(ln).y(), yr = at.at(rn).y(), s = 0.5 * (yl - yr), yc = 0.5 * (yl + yr);
    if (std::abs(at.at(ln).x() - axle.x) > 1e-6 || std::abs(at.at(rn).x() - axle.x) > 1e-6)
      throw input_error(where, label + ": the roll nodes must lie at the axle's x");
    auto& rocker = rockers[t.name()];
    rocker.x = axle.x;
    rocker.z = z_rocker;
    const double k = t.stiffness_n_m_per_rad() / (2 * s * s);
    const double c = t.damping_n_m_s_per_rad() / (2 * s * s);
    spring_and_dashpot(d.node_number.at(ln), node_on(rocker, yl), tie_n_per_m, 0, label + " tie");
    spring_and_dashpot(d.node_number.at(rn), node_on(rocker, yr), tie_n_per_m, 0, label + " tie");
    spring_and_dashpot(node_on(rocker, yl), node_on(axle, yl), k, c, label);
    spring_and_dashpot(node_on(rocker, yr), node_on(axle, yr), k, c, label);
    spring_and_dashpot(node_on(rocker, yc), node_on(axle, yc), -2 * k, -2 * c, label + " heave");
    if (c > 0)
      throw input_error(where, label + ": anti-roll-bar damping is not modelled in CalculiX");
  }
  // The stiff beams: B32R through their nodes in y order (midside nodes added).
  std::ostringstream beams;
  beams << "*MATERIAL, NAME=RIGIDBEAM\n*ELASTIC\n2.1e13, 0.3\n*DENSITY\n1.\n";
  int beam_set = 0;
  auto write_line = [&](const beam_line& line) {
    const std::string set = "RB" + std::to_string(++beam_set);
    std::vector<std::pair<double, int>> ys;
    for (const auto& [k, n] : line.node) ys.push_back({k * 1e-4, n});
    elements << "*ELEMENT, TYPE=B32R, ELSET=" << set << "\n";
    for (std::size_t i = 0; i + 1 < ys.size(); ++i) {
      const int mid = add_node(line.x, 0.5 * (ys[i].first + ys[i + 1].first), line.z);
      boundaries << mid << ", 1, 2\n";
      elements << ++next_element << ", " << ys[i].second << ", " << mid << ", " << ys[i + 1].second
               << "\n";
    }
    beams << "*BEAM SECTION, ELSET=" << set
          << ", MATERIAL=RIGIDBEAM, SECTION=RECT\n0.3, 0.3\n0., 0., 1.\n";
  };
  for (const auto& [name, line] : rigids) write_line(line);
  for (const auto& [name, line] : rockers) write_line(line);
  std::ostringstream s;
  s << d.text << "*NODE\n"
    << nodes.str() << elements.str() << props.str() << beams.str() << "*BOUNDARY\n"
    << boundaries.str() << "*NSET, NSET=SEATS\n";
  vehicle_deck out;
  for (const auto& n : seat_nodes) {
    if (!d.node_number.count(n))
      throw input_error(where, "FE body '" + body.name() + "' has no node '" + n + "'");
    out.seat_numbers.push_back(d.node_number.at(n));
    s << d.node_number.at(n) << "\n";
  }
  out.text = s.str();
  out.load = load;
  out.damping_over_stiffness = damping_over_stiffness;
  return out;
}

config::Vehicle load_vehicle_config(const std::string& vehicle_preset_or_path, std::string& where) {
  fs::path path(vehicle_preset_or_path);
  if (vehicle_preset_or_path.find('/') == std::string::npos && path.extension().empty())
    path = fs::path(config_dir()) / "vehicles" / (vehicle_preset_or_path + ".textproto");
  config::Vehicle cfg;
  common::load_config(path, cfg);
  where = path.string();
  return cfg;
}

}  // namespace

harmonic_frf calculix_floor_acceleration_frf(const config::FeBody& body,
                                             const std::string& vehicle_preset_or_path,
                                             const std::string& contact,
                                             const std::vector<std::string>& seat_nodes,
                                             const std::vector<frequency_step>& steps,
                                             int coupled_modes, const fs::path& keep_dir) {
  std::string where;
  const config::Vehicle cfg = load_vehicle_config(vehicle_preset_or_path, where);
  // The body's elastic damping as material structural damping of loss factor 2ζ: at each of
  // its free modes' resonances that is busride's viscous ζ, and it damps the body alone (modal
  // damping ζ on every mode of the whole vehicle added ζ to the suspension modes as well).
  deck_variant variant;
  variant.structural_damping = 2.0 * cfg.flexible_body().damping_ratio();
  const vehicle_deck v = build_vehicle_deck(body, cfg, where, contact, seat_nodes, variant);
  const auto& load = v.load;
  const auto& seat_numbers = v.seat_numbers;
  const double damping_over_stiffness = v.damping_over_stiffness;
  std::ostringstream s;
  s << v.text;
  s << "*STEP\n*FREQUENCY, STORAGE=YES\n" << coupled_modes << "\n*END STEP\n";
  for (const auto& st : steps) {
    if (!(st.lower_hz > 0) || st.upper_hz < st.lower_hz || st.points < 1)
      throw input_error(where, "a steady-state step needs 0 < lower <= upper and points >= 1");
    s << "*STEP\n*STEADY STATE DYNAMICS\n"
      << num(st.lower_hz) << ", " << num(st.upper_hz) << ", " << st.points << "\n*CLOAD\n";
    for (const auto& [node, force] : load) s << node << ", 3, " << num(force) << "\n";
    s << "*NODE PRINT, NSET=SEATS\nU\n*END STEP\n";
  }
  const std::string job = "ssd";
  const std::string dat = run_ccx(s.str(), job, keep_dir);
  const std::string dat_name =
      (keep_dir.empty() ? fs::path(job + ".dat") : keep_dir / (job + ".dat")).string();
  harmonic_frf out;
  out.vehicle_mode_hz = parse_frequency_dat(dat, dat_name).frequency_hz;
  if (steps.empty()) return out;
  const auto res = parse_steady_state_dat(dat, dat_name);
  out.frequency_hz = res.frequency_hz;
  out.acceleration.resize(static_cast<int>(res.frequency_hz.size()),
                          static_cast<int>(seat_nodes.size()));
  for (std::size_t k = 0; k < res.frequency_hz.size(); ++k) {
    const double w = 2.0 * M_PI * res.frequency_hz[k];
    const std::complex<double> tyre(1.0, w * damping_over_stiffness);
    for (std::size_t i = 0; i < seat_numbers.size(); ++i) {
      const auto it = res.displacement[k].find(seat_numbers[i]);
      if (it == res.displacement[k].end())
        throw input_error(dat_name, "no displacement of seat node '" + seat_nodes[i] + "' at " +
                                        num(res.frequency_hz[k]) + " Hz");
      out.acceleration(static_cast<int>(k), static_cast<int>(i)) = -w * w * it->second(2) * tyre;
    }
  }
  return out;
}

harmonic_frf calculix_direct_floor_acceleration_frf(const config::FeBody& body,
                                                    const std::string& vehicle_preset_or_path,
                                                    const std::string& contact,
                                                    const std::vector<std::string>& seat_nodes,
                                                    const std::vector<double>& frequency_hz,
                                                    const fs::path& keep_dir) {
  using complex = std::complex<double>;
  std::string where;
  const config::Vehicle cfg = load_vehicle_config(vehicle_preset_or_path, where);
  // The dashpots as springs s·c: s keeps s·c near the suspension springs, so K + s·C − K loses
  // few digits to the 1e10 N/m ties of the anti-roll-bar rockers.
  constexpr double dashpot_scale = 10.0;
  deck_variant plain;
  plain.dashpots_as_springs = -1;
  deck_variant dashpots = plain;
  dashpots.dashpots_as_springs = dashpot_scale;
  deck_variant stiffer = plain;
  stiffer.modulus_factor = 2.0;
  // The load and seat nodes are those of every variant; the tyres' own zero loads keep them.
  const vehicle_deck base = build_vehicle_deck(body, cfg, where, contact, seat_nodes, plain);
  std::string zero_loads;
  for (const auto& [node, force] : base.load) zero_loads += std::to_string(node) + ", 3, 0.\n";
  auto deck_of = [&](const deck_variant& variant) {
    return build_vehicle_deck(body, cfg, where, contact, seat_nodes, variant).text;
  };
  const stored_matrices k_body2 =
      assemble_matrices(deck_of(stiffer), zero_loads, "body_stiffness", keep_dir, false);
  const stored_matrices k_dash =
      assemble_matrices(deck_of(dashpots), zero_loads, "dashpots", keep_dir, false);
  const stored_matrices k = assemble_matrices(base.text, zero_loads, "vehicle", keep_dir, true);
  const auto& dof = k.dof;
  if (k_body2.dof != dof || k_dash.dof != dof)
    throw input_error(where,
                      "CalculiX numbered the degrees of freedom of the deck variants "
                      "differently; their matrices cannot be combined");
  const int n = static_cast<int>(dof.size());
  const Eigen::SparseMatrix<double> K = sparse_of(k.stiffness, n), M = sparse_of(k.mass, n);
  const Eigen::SparseMatrix<double> K_body = sparse_of(k_body2.stiffness, n) - K;
  const Eigen::SparseMatrix<double> C =
      (sparse_of(k_dash.stiffness, n) - K) / dashpot_scale +
      cfg.flexible_body().stiffness_proportional_damping_s() * K_body;
  const double eta = 2.0 * cfg.flexible_body().damping_ratio();
  auto rows_of = [&](int node) { return vertical_rows(dof, node, where); };
  Eigen::VectorXcd force = Eigen::VectorXcd::Zero(n);
  for (const auto& [node, f] : base.load) {
    const auto rows = rows_of(node);
    for (const int r : rows) force(r) += f / static_cast<double>(rows.size());
  }
  std::vector<std::vector<int>> seat_rows;
  for (const int node : base.seat_numbers) seat_rows.push_back(rows_of(node));
  harmonic_frf out;
  out.frequency_hz = frequency_hz;
  out.acceleration.resize(static_cast<int>(frequency_hz.size()),
                          static_cast<int>(seat_nodes.size()));
  const Eigen::SparseMatrix<complex> Kc =
      K.cast<complex>() + complex(0, eta) * K_body.cast<complex>();
  const Eigen::SparseMatrix<complex> Cc = C.cast<complex>(), Mc = M.cast<complex>();
  for (std::size_t k_f = 0; k_f < frequency_hz.size(); ++k_f) {
    const double w = 2.0 * M_PI * frequency_hz[k_f];
    if (!(w > 0)) throw input_error(where, "direct FRF: frequencies must be positive");
    const Eigen::SparseMatrix<complex> A = Kc + complex(0, w) * Cc - complex(w * w, 0) * Mc;
    Eigen::UmfPackLU<Eigen::SparseMatrix<complex>> lu(A);
    if (lu.info() != Eigen::Success)
      throw input_error(where, "direct FRF: the vehicle's dynamic stiffness is singular at " +
                                   num(frequency_hz[k_f]) + " Hz");
    const Eigen::VectorXcd u = lu.solve(force);
    const complex tyre(1.0, w * base.damping_over_stiffness);
    for (std::size_t i = 0; i < seat_rows.size(); ++i) {
      complex z = 0;
      for (const int r : seat_rows[i]) z += u(r);
      z /= static_cast<double>(seat_rows[i].size());
      out.acceleration(static_cast<int>(k_f), static_cast<int>(i)) = -w * w * z * tyre;
    }
  }
  return out;
}

}  // namespace busride::vehicle::fem
