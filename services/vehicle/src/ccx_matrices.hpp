#pragma once
// CalculiX's stiffness and mass matrices (SOLVER=MATRIXSTORAGE), shared by the static correction
// of the modes (fe_reduction.cpp) and the direct FRF (fe_frf.cpp); parsed in ccx_parse.cpp.
#include <Eigen/SparseCore>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace busride::vehicle::fem::detail {

// K and M as ccx's SOLVER=MATRIXSTORAGE writes them: .sti and .mas hold "row column value" of
// one triangle (1-based), .dof each row's "node.direction".
struct stored_matrices {
  std::vector<std::pair<int, int>> dof;  // per row: node, direction 1-3 (4-6: rotations)
  std::vector<Eigen::Triplet<double>> stiffness, mass;  // both triangles, 0-based
};

// Runs ccx on `model` (a deck without steps) with a *FREQUENCY, SOLVER=MATRIXSTORAGE step and
// the zero loads `zero_loads` (*CLOAD lines: ccx keeps a loaded node in the system), and parses
// its matrices (the mass only `with_mass`). Errors name the file and line.
stored_matrices assemble_matrices(const std::string& model, const std::string& zero_loads,
                                  const std::string& job, const std::filesystem::path& keep_dir,
                                  bool with_mass);

Eigen::SparseMatrix<double> sparse_of(const std::vector<Eigen::Triplet<double>>& entries, int n);

// Rows of a node's vertical DOF. ccx expands a beam node into its section's nodes and labels
// their rows with the beam node's number, all in one run (one triplet after another): the node's
// motion is their mean (as ccx prints it), and a point force spreads evenly over them. A node
// ccx keeps in the system itself (a knot: a spring's end, a loaded or held node) has its own row
// before the run of its section's nodes, and that row is the node: with the tyre load spread
// over the run as well, the direct solution was 1.3 % low at 1.3 Hz, and exact on its own row.
std::vector<int> vertical_rows(const std::vector<std::pair<int, int>>& dof, int node,
                               const std::string& where);

}  // namespace busride::vehicle::fem::detail
