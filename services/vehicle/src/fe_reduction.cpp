#include <Eigen/UmfPackSupport>

#include <cmath>
#include <map>

#include "busride/common/error.hpp"
#include "busride/vehicle/fe_body.hpp"
#include "ccx_matrices.hpp"
#include "fe_common.hpp"

namespace busride::vehicle::fem {
namespace {

using common::input_error;
namespace fs = std::filesystem;
using detail::assemble_matrices;
using detail::num;
using detail::sparse_of;
using detail::stored_matrices;
using detail::vertical_rows;

// The static correction of compute_body_modes: the free body's vertical response at every mount
// node to a vertical unit force at each, solved directly from ccx's K and M at two low
// frequencies (the free body is singular at 0), less the kept modes' Σ φφ'/(ω² − w²), leaves
// the rigid-body part −P/w² and the residual flexibility R of the modes not kept (to (w/ω)²,
// 1e-3 here); the two frequencies separate them. R = V Λ Vᵀ gives pseudo-modes of unit modal mass
// at the first mode not kept, shape ω_r √λ V: their quasi-static part is R exactly. `res` is the
// *FREQUENCY result (its first six modes rigid), `numbering` its deck.
void add_static_correction(const config::FeBody& body, const frequency_result& res,
                           const deck& numbering, int kept, config::BodyModes& out,
                           const fs::path& keep_dir) {
  const double next_hz = res.frequency_hz[static_cast<std::size_t>(kept + 6)];
  const std::string job = "free_body";
  const stored_matrices k =
      assemble_matrices(model_deck(body).text, "MOUNTS, 3, 0.\n", job, keep_dir, true);
  const std::string shown = (keep_dir.empty() ? fs::path(job) : keep_dir / job / job).string();
  const int n = static_cast<int>(k.dof.size());
  const int n_mount = out.mount_nodes_size();
  std::vector<std::vector<int>> rows;
  for (const auto& node : out.mount_nodes())
    rows.push_back(vertical_rows(k.dof, numbering.node_number.at(node.name()), shown + ".dof"));
  Eigen::MatrixXd force = Eigen::MatrixXd::Zero(n, n_mount);
  for (int j = 0; j < n_mount; ++j)
    for (const int r : rows[static_cast<std::size_t>(j)])
      force(r, j) = 1.0 / static_cast<double>(rows[static_cast<std::size_t>(j)].size());
  const Eigen::SparseMatrix<double> stiffness = sparse_of(k.stiffness, n),
                                    mass = sparse_of(k.mass, n);
  // d(w) = exact − kept-mode response = −P/w² + R + O(w²/ω_r²), P the rigid-body part: two
  // frequencies eliminate P without any rigid-body model (R = (wa² da − wb² db)/(wa² − wb²)).
  auto beyond_kept = [&](double w0) {
    const Eigen::SparseMatrix<double> a = stiffness - (w0 * w0) * mass;
    Eigen::UmfPackLU<Eigen::SparseMatrix<double>> lu(a);
    if (lu.info() != Eigen::Success)
      throw input_error(shown, "the free body's dynamic stiffness at " + num(w0 / (2 * M_PI)) +
                                   " Hz cannot be factorised");
    const Eigen::MatrixXd u = lu.solve(force);
    Eigen::MatrixXd d(n_mount, n_mount);
    for (int i = 0; i < n_mount; ++i)
      for (int j = 0; j < n_mount; ++j) {
        double exact = 0;
        for (const int r : rows[static_cast<std::size_t>(i)]) exact += u(r, j);
        exact /= static_cast<double>(rows[static_cast<std::size_t>(i)].size());
        double modal = 0;
        for (const auto& mode : out.modes()) {
          const double w = 2.0 * M_PI * mode.frequency_hz();
          modal += mode.shape(i).uz_m() * mode.shape(j).uz_m() / mode.modal_mass_kg() /
                   (w * w - w0 * w0);
        }
        d(i, j) = exact - modal;
      }
    return d;
  };
  const double w1 = 2.0 * M_PI * out.modes(0).frequency_hz();
  const double wa = 0.2 * w1, wb = 0.4 * w1;
  const Eigen::MatrixXd residual =
      (wa * wa * beyond_kept(wa) - wb * wb * beyond_kept(wb)) / (wa * wa - wb * wb);
  const Eigen::MatrixXd sym = 0.5 * (residual + residual.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sym);
  const double largest = eig.eigenvalues().cwiseAbs().maxCoeff();
  if (!(largest > 0) || eig.eigenvalues().minCoeff() < -1e-3 * largest)
    throw input_error(shown,
                      "the residual flexibility of the modes not kept is not positive "
                      "(smallest eigenvalue " +
                          num(eig.eigenvalues().minCoeff()) + " m/N, largest " + num(largest) +
                          "): are the kept modes those of this body?");
  const double wr = 2.0 * M_PI * next_hz;
  for (int c = n_mount - 1; c >= 0; --c) {  // largest first
    const double lambda = eig.eigenvalues()(c);
    if (lambda <= 1e-9 * largest) continue;
    auto* mode = out.add_residual_modes();
    mode->set_frequency_hz(next_hz);
    mode->set_modal_mass_kg(1.0);
    for (int i = 0; i < n_mount; ++i) {
      auto* sh = mode->add_shape();
      sh->set_node(out.mount_nodes(i).name());
      sh->set_uz_m(wr * std::sqrt(lambda) * eig.eigenvectors()(i, c));
    }
  }
  out.set_residual_after_modes(out.modes_size());
}

}  // namespace

config::BodyModes compute_body_modes(const config::FeBody& body, int elastic_modes,
                                     const fs::path& keep_dir, bool static_correction) {
  validate_fe_body(body, "FE body '" + body.name() + "'");
  const int wanted = elastic_modes > 0 ? elastic_modes : body.elastic_modes();
  if (wanted <= 0)
    throw input_error("FE body '" + body.name() + "'", "elastic_modes: ask for at least one mode");
  // Six rigid-body modes, the elastic ones, and the next (where the static correction sits).
  const deck d = frequency_deck(body, wanted + 7);
  const std::string job = "modes";
  const std::string dat = run_ccx(d.text, job, keep_dir);
  const std::string where =
      (keep_dir.empty() ? fs::path(job + ".dat") : keep_dir / (job + ".dat")).string();
  const auto res = parse_frequency_dat(dat, where);
  if (static_cast<int>(res.frequency_hz.size()) < wanted + 7)
    throw input_error(where, "ccx found " + std::to_string(res.frequency_hz.size()) + " modes, " +
                                 std::to_string(wanted + 7) + " were asked for");
  // A free body has six rigid-body modes at (numerically) 0 Hz.
  const double first_elastic = res.frequency_hz[6];
  const double rigid_max = res.frequency_hz[5];
  if (!(first_elastic > 0) || rigid_max > 0.01 * first_elastic)
    throw input_error(where, "mode 6 at " + num(rigid_max) + " Hz and mode 7 at " +
                                 num(first_elastic) +
                                 " Hz: a free body has six rigid-body modes near 0 Hz (is the "
                                 "model connected, and free of supports?)");
  config::BodyModes out;
  out.set_fe_body(body.name());
  out.set_solver("CalculiX ccx, B32R beams, *FREQUENCY (free body), mass-normalised modes");
  const auto mp = compute_mass_properties(body);
  out.set_mass_kg(mp.mass_kg);
  out.set_cg_x_m(mp.cg_x_m);
  out.set_cg_y_m(mp.cg_y_m);
  out.set_cg_z_m(mp.cg_z_m);
  out.set_pitch_inertia_kg_m2(mp.pitch_inertia_kg_m2);
  out.set_roll_inertia_kg_m2(mp.roll_inertia_kg_m2);
  out.set_rigid_mode_max_hz(rigid_max);
  std::map<std::string, const config::FeNode*> node;
  for (const auto& n : body.nodes()) node[n.name()] = &n;
  for (const auto& m : body.mount_nodes()) *out.add_mount_nodes() = *node.at(m);
  for (int i = 6; i < wanted + 6; ++i) {
    const auto& disp = res.displacement[static_cast<std::size_t>(i)];
    double largest = 0;
    for (const auto& m : body.mount_nodes()) {
      const auto it = disp.find(d.node_number.at(m));
      if (it == disp.end())
        throw input_error(where, "mode " + std::to_string(i + 1) +
                                     ": no displacement printed for "
                                     "mount node '" +
                                     m + "'");
      largest = std::max(largest, it->second.cwiseAbs().maxCoeff());
    }
    if (!(largest > 0))
      throw input_error(where, "mode " + std::to_string(i + 1) + " does not move any mount node");
    auto* mode = out.add_modes();
    mode->set_number(i + 1);
    mode->set_frequency_hz(res.frequency_hz[static_cast<std::size_t>(i)]);
    // ccx normalises φᵀMφ = 1; scaled by 1/largest, the generalized mass is 1/largest².
    mode->set_modal_mass_kg(1.0 / (largest * largest));
    for (const auto& m : body.mount_nodes()) {
      const Eigen::Vector3d u = disp.at(d.node_number.at(m)) / largest;
      auto* s = mode->add_shape();
      s->set_node(m);
      s->set_ux_m(u.x());
      s->set_uy_m(u.y());
      s->set_uz_m(u.z());
    }
  }
  if (static_correction) add_static_correction(body, res, d, wanted, out, keep_dir);
  return out;
}
}  // namespace busride::vehicle::fem
