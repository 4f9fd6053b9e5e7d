#include <cmath>
#include <cstdlib>
#include <sstream>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/vehicle/fe_body.hpp"
#include "ccx_matrices.hpp"
#include "fe_common.hpp"

namespace busride::vehicle::fem {
namespace {

using common::input_error;
namespace fs = std::filesystem;
using detail::num;

// Parses the leading numbers of a line; returns how many were read.
std::vector<double> numbers_of(const std::string& line) {
  std::vector<double> out;
  const char* p = line.c_str();
  while (*p) {
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p) break;
    out.push_back(v);
    p = end;
  }
  return out;
}

bool starts_with_words(const std::string& line, const std::string& words) {
  const auto first = line.find_first_not_of(' ');
  return first != std::string::npos && line.compare(first, words.size(), words) == 0;
}

}  // namespace

frequency_result parse_frequency_dat(const std::string& dat, const std::string& where) {
  frequency_result r;
  std::istringstream in(dat);
  std::string line;
  int line_no = 0;
  bool in_table = false, table_done = false;
  int mode = -1;
  bool in_block = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find("E I G E N V A L U E   O U T P U T") != std::string::npos) {
      in_table = true;
      continue;
    }
    if (in_table && !table_done) {
      const auto v = numbers_of(line);
      if (v.size() == 5) {
        if (static_cast<int>(v[0]) != static_cast<int>(r.frequency_hz.size()) + 1)
          throw input_error(common::location(where, line_no, 1),
                            "eigenvalue table out of order (mode " + std::to_string(v[0]) + ")");
        // Columns: mode, eigenvalue, ω (rad/time), f (cycles/time), imaginary part.
        r.frequency_hz.push_back(v[3]);
      } else if (!r.frequency_hz.empty() && line.find_first_not_of(' ') == std::string::npos) {
        table_done = true;
      }
      continue;
    }
    if (line.find("E I G E N V A L U E    N U M B E R") != std::string::npos) {
      const auto v = numbers_of(line.substr(line.find("N U M B E R") + 11));
      if (v.empty()) throw input_error(common::location(where, line_no, 1), "mode number missing");
      mode = static_cast<int>(v[0]) - 1;
      if (mode < 0 || mode >= static_cast<int>(r.frequency_hz.size()))
        throw input_error(common::location(where, line_no, 1),
                          "displacements of mode " + std::to_string(mode + 1) +
                              " that the eigenvalue table does not list");
      r.displacement.resize(r.frequency_hz.size());
      in_block = false;
      continue;
    }
    if (starts_with_words(line, "displacements")) {
      in_block = mode >= 0;
      continue;
    }
    if (in_block) {
      const auto v = numbers_of(line);
      if (v.size() == 4) {
        r.displacement[static_cast<std::size_t>(mode)][static_cast<int>(v[0])] = {v[1], v[2], v[3]};
      } else if (line.find_first_not_of(' ') != std::string::npos) {
        in_block = false;
      }
    }
  }
  if (r.frequency_hz.empty())
    throw input_error(where, "no eigenvalue table (E I G E N V A L U E   O U T P U T) found");
  r.displacement.resize(r.frequency_hz.size());
  for (double f : r.frequency_hz)
    if (!std::isfinite(f)) throw input_error(where, "a non-finite frequency in the table");
  return r;
}

harmonic_result parse_steady_state_dat(const std::string& dat, const std::string& where) {
  harmonic_result r;
  std::istringstream in(dat);
  std::string line;
  int line_no = 0;
  int block = -1;  // 0: real part, 1: imaginary part of the current frequency
  bool in_block = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (starts_with_words(line, "displacements")) {
      const auto at = line.find("time");
      const auto v =
          at == std::string::npos ? std::vector<double>{} : numbers_of(line.substr(at + 4));
      if (v.empty())
        throw input_error(common::location(where, line_no, 1), "displacement block without time");
      if (r.frequency_hz.empty() || block == 1 || std::abs(v[0] - r.frequency_hz.back()) > 0) {
        if (block == 0)
          throw input_error(common::location(where, line_no, 1),
                            "frequency " + num(r.frequency_hz.back()) + " has no imaginary part");
        r.frequency_hz.push_back(v[0]);
        r.displacement.emplace_back();
        block = 0;
      } else {
        block = 1;
      }
      in_block = true;
      continue;
    }
    if (in_block) {
      const auto v = numbers_of(line);
      if (v.size() == 4) {
        auto& u = r.displacement.back()[static_cast<int>(v[0])];
        for (int k = 0; k < 3; ++k) {
          if (block == 0)
            u(k) = {v[static_cast<std::size_t>(k) + 1], u(k).imag()};
          else
            u(k) = {u(k).real(), v[static_cast<std::size_t>(k) + 1]};
        }
      } else if (line.find_first_not_of(' ') != std::string::npos) {
        in_block = false;
      }
    }
  }
  if (r.frequency_hz.empty()) throw input_error(where, "no steady-state displacement blocks found");
  if (block == 0)
    throw input_error(where, "frequency " + num(r.frequency_hz.back()) + " has no imaginary part");
  return r;
}

namespace {

// Calls `take(line_no, line)` for each non-blank line of `text`.
template <class F>
void for_each_line(const std::string& text, F take) {
  std::istringstream in(text);
  int line_no = 0;
  for (std::string l; std::getline(in, l);)
    if (++line_no, l.find_first_not_of(" \t\r") != std::string::npos) take(line_no, l);
}

std::vector<Eigen::Triplet<double>> parse_stored_values(const std::string& values, long rows,
                                                        const std::string& where) {
  std::vector<Eigen::Triplet<double>> out;
  for_each_line(values, [&](int line_no, const std::string& l) {
    long r = 0, c = 0;
    double v = 0;
    std::istringstream f(l);
    if (!(f >> r >> c >> v) || r < 1 || c < 1 || r > rows || c > rows || !std::isfinite(v))
      throw input_error(
          common::location(where, line_no, 1),
          "expected 'row column value' within " + std::to_string(rows) + " rows, got '" + l + "'");
    out.emplace_back(static_cast<int>(r - 1), static_cast<int>(c - 1), v);
    if (r != c) out.emplace_back(static_cast<int>(c - 1), static_cast<int>(r - 1), v);
  });
  return out;
}

}  // namespace

namespace detail {

stored_matrices assemble_matrices(const std::string& model, const std::string& zero_loads,
                                  const std::string& job, const fs::path& keep_dir,
                                  bool with_mass) {
  const fs::path kept = keep_dir.empty() ? fs::path{} : keep_dir / job;
  const auto files = run_ccx_outputs(
      model + "*STEP\n*FREQUENCY, SOLVER=MATRIXSTORAGE\n1\n*CLOAD\n" + zero_loads + "*END STEP\n",
      job, {"sti", "mas", "dof"}, kept);
  const std::string shown = (kept.empty() ? fs::path(job) : kept / job).string();
  stored_matrices m;
  for_each_line(files.at("dof"), [&](int line_no, const std::string& l) {
    int node = 0, dir = 0;
    char dot = 0;
    std::istringstream f(l);
    if (!(f >> node >> dot >> dir) || dot != '.' || node <= 0 || dir < 1 || dir > 6)
      throw input_error(common::location(shown + ".dof", line_no, 1),
                        "expected node.direction, got '" + l + "'");
    m.dof.push_back({node, dir});
  });
  const long rows = static_cast<long>(m.dof.size());
  m.stiffness = parse_stored_values(files.at("sti"), rows, shown + ".sti");
  if (with_mass) m.mass = parse_stored_values(files.at("mas"), rows, shown + ".mas");
  return m;
}

Eigen::SparseMatrix<double> sparse_of(const std::vector<Eigen::Triplet<double>>& entries, int n) {
  Eigen::SparseMatrix<double> out(n, n);
  out.setFromTriplets(entries.begin(), entries.end());
  return out;
}

std::vector<int> vertical_rows(const std::vector<std::pair<int, int>>& dof, int node,
                               const std::string& where) {
  std::vector<int> rows;
  for (std::size_t i = 0; i < dof.size(); ++i)
    if (dof[i] == std::pair<int, int>{node, 3}) rows.push_back(static_cast<int>(i));
  if (rows.empty())
    throw input_error(where,
                      "CalculiX's matrices have no vertical DOF of node " + std::to_string(node));
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i] - rows[i - 1] > 3) return {rows.front()};  // its own row, then its section's
  return rows;
}

}  // namespace detail

}  // namespace busride::vehicle::fem
