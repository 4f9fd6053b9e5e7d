#include "busride/vehicle/fe_body.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include <google/protobuf/text_format.h>
#include <Eigen/UmfPackSupport>

#include "busride/common/error.hpp"
#include "busride/common/process.hpp"
#include "busride/common/text_config.hpp"
#include "busride/vehicle/vehicle_model.hpp"

namespace busride::vehicle::fem {
namespace {

using common::input_error;
namespace fs = std::filesystem;

std::string num(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  std::string t = s.str();
  // ccx reads an entry without a decimal point as an integer (a DOF number in *SPRING).
  if (t.find_first_of(".eE") == std::string::npos) t += ".";
  return t;
}

Eigen::Vector3d position(const config::FeNode& n) {
  return {n.x_m(), n.y_m(), n.z_m()};
}

double section_area(const config::FeSection& s) {
  if (s.shape() == config::FeSection::RECT) return s.height_m() * s.width_m();
  const double h = s.height_m(), w = s.width_m(), t = s.wall_m();
  return h * w - (h - 2 * t) * (w - 2 * t);
}

// A temporary folder removed with everything in it when the object goes.
class temp_dir {
 public:
  temp_dir() {
    std::string pattern = (fs::temp_directory_path() / "busride-ccx-XXXXXX").string();
    if (!mkdtemp(pattern.data()))
      throw input_error(pattern,
                        std::string("cannot create a temporary folder: ") + std::strerror(errno));
    path_ = pattern;
  }
  ~temp_dir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  temp_dir(const temp_dir&) = delete;
  temp_dir& operator=(const temp_dir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string tail_of(const fs::path& file, std::size_t lines) {
  std::ifstream in(file);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string out;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i)
    out += "\n  " + all[i];
  return out;
}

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
    const std::string set = "B" + std::to_string(++group_number);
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
    const std::string set = "M" + std::to_string(++mass_number);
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

std::string run_ccx(const std::string& deck_text, const std::string& job,
                    const fs::path& keep_dir) {
  return run_ccx_outputs(deck_text, job, {"dat"}, keep_dir).at("dat");
}

std::map<std::string, std::string> run_ccx_outputs(const std::string& deck_text,
                                                   const std::string& job,
                                                   const std::vector<std::string>& extensions,
                                                   const fs::path& keep_dir) {
  const temp_dir dir;
  const fs::path inp = dir.path() / (job + ".inp");
  {
    std::ofstream out(inp);
    out << deck_text;
    out.close();
    if (!out) throw input_error(inp.string(), "cannot write the CalculiX deck");
  }
  const char* env = std::getenv("BUSRIDE_CCX");
  const std::string ccx = env && *env ? env : "ccx";
  const fs::path log = dir.path() / (job + ".log");
  common::spawn_options o;
  o.stdout_file = log;
  o.stderr_to_stdout = true;
  o.working_directory = dir.path();
  // One thread: the machine is shared, and the decks are small.
  o.environment =
      common::environment_with({{"OMP_NUM_THREADS", "1"}, {"CCX_NPROC_EQUATION_SOLVER", "1"}});
  int status = 0;
  try {
    status = common::spawn({ccx, "-i", job}, o).wait();
  } catch (const std::runtime_error& e) {
    throw input_error(ccx, std::string("CalculiX not found (install calculix-ccx, or set "
                                       "BUSRIDE_CCX): ") +
                               e.what());
  }
  if (!keep_dir.empty()) {
    std::error_code ec;
    fs::create_directories(keep_dir, ec);
    for (const auto& entry : fs::directory_iterator(dir.path()))
      fs::copy(entry.path(), keep_dir / entry.path().filename(),
               fs::copy_options::overwrite_existing, ec);
  }
  const std::string tail = tail_of(log, 12);
  // Name the kept copy when there is one: the temporary folder is gone once this returns.
  const std::string shown_inp = (keep_dir.empty() ? inp : keep_dir / inp.filename()).string();
  const std::string shown_log = (keep_dir.empty() ? log : keep_dir / log.filename()).string();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw input_error(shown_inp,
                      "ccx failed (" +
                          (WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status))
                                               : "exit " + std::to_string(WEXITSTATUS(status))) +
                          "); the end of its log:" + tail);
  // ccx exits 0 after some input errors: its log says *ERROR.
  {
    std::ifstream in(log);
    int line_no = 0;
    for (std::string l; std::getline(in, l);) {
      ++line_no;
      if (l.find("*ERROR") != std::string::npos)
        throw input_error(common::location(shown_log, line_no, 1),
                          "ccx reported an error in " + shown_inp + ": " + l + tail);
    }
  }
  std::map<std::string, std::string> out;
  for (const auto& ext : extensions) {
    const fs::path file = dir.path() / (job + "." + ext);
    if (!fs::exists(file))
      throw input_error(shown_inp, "ccx wrote no ." + ext + " file; the end of its log:" + tail);
    out[ext] = common::read_text_file(file);
  }
  return out;
}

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

// K and M as ccx's SOLVER=MATRIXSTORAGE writes them: .sti and .mas hold "row column value" of
// one triangle (1-based), .dof each row's "node.direction".
struct stored_matrices {
  std::vector<std::pair<int, int>> dof;  // per row: node, direction 1-3 (4-6: rotations)
  std::vector<Eigen::Triplet<double>> stiffness, mass;  // both triangles, 0-based
};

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

// Runs ccx on `model` (a deck without steps) with a *FREQUENCY, SOLVER=MATRIXSTORAGE step and
// the zero loads `zero_loads` (*CLOAD lines: ccx keeps a loaded node in the system), and parses
// its matrices (the mass only `with_mass`). Errors name the file and line.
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

// Rows of a node's vertical DOF. ccx expands a beam node into its section's nodes and labels
// their rows with the beam node's number, all in one run (one triplet after another): the node's
// motion is their mean (as ccx prints it), and a point force spreads evenly over them. A node
// ccx keeps in the system itself (a knot: a spring's end, a loaded or held node) has its own row
// before the run of its section's nodes, and that row is the node: with the tyre load spread
// over the run as well, the direct solution was 1.3 % low at 1.3 Hz, and exact on its own row.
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

void write_body_modes(const config::BodyModes& modes, const fs::path& path) {
  std::string text;
  google::protobuf::TextFormat::Printer printer;
  if (!printer.PrintToString(modes, &text))
    throw input_error(path.string(), "cannot format the modes file");
  std::ofstream out(path);
  out << "# proto-file: configs/schema/fe_body.proto\n# proto-message: busride.config.BodyModes\n"
      << "# Written by `busride fem-modes` from the FE body '" << modes.fe_body()
      << "'; regenerate it after changing that body.\n"
      << text;
  out.close();
  if (!out) throw input_error(path.string(), "cannot write the modes file");
}

config::BodyModes load_body_modes(const fs::path& path) {
  if (!fs::exists(path)) throw input_error(path.string(), "no such modes file");
  config::BodyModes modes;
  common::load_config(path, modes);
  if (modes.modes_size() == 0) throw input_error(path.string(), "modes: the file lists no mode");
  std::set<std::string> nodes;
  for (const auto& n : modes.mount_nodes()) nodes.insert(n.name());
  auto check = [&](const config::ElasticMode& m, const std::string& label) {
    if (!(m.frequency_hz() > 0) || !(m.modal_mass_kg() > 0) || !std::isfinite(m.modal_mass_kg()))
      throw input_error(path.string(), label + ": needs frequency_hz > 0 and modal_mass_kg > 0");
    if (m.shape_size() != static_cast<int>(nodes.size()))
      throw input_error(path.string(), label + ": " + std::to_string(m.shape_size()) +
                                           " shape entries for " + std::to_string(nodes.size()) +
                                           " mount nodes");
    for (const auto& s : m.shape())
      if (!nodes.count(s.node()))
        throw input_error(path.string(), label + ": unknown mount node '" + s.node() + "'");
  };
  for (const auto& m : modes.modes()) check(m, "modes " + std::to_string(m.number()));
  for (int k = 0; k < modes.residual_modes_size(); ++k)
    check(modes.residual_modes(k), "residual_modes[" + std::to_string(k) + "]");
  if (modes.residual_modes_size() > 0 &&
      (modes.residual_after_modes() < 1 || modes.residual_after_modes() > modes.modes_size()))
    throw input_error(path.string(),
                      "residual_after_modes: " + std::to_string(modes.residual_after_modes()) +
                          " for a file of " + std::to_string(modes.modes_size()) + " modes");
  return modes;
}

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
      const std::string set = "K" + std::to_string(next_element + 1);
      elements << "** " << label << "\n*ELEMENT, TYPE=SPRINGA, ELSET=" << set << "\n"
               << ++next_element << ", " << upper << ", " << lower << "\n";
      props << "*SPRING, ELSET=" << set << "\n" << num(k) << "\n";
    }
    if (c > 0 && variant.dashpots_as_springs >= 0) {  // < 0: left out
      const bool as_spring = variant.dashpots_as_springs > 0;
      const std::string set = "C" + std::to_string(next_element + 1);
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
