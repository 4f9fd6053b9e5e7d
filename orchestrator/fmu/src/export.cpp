#include "busride/fmu/export.hpp"

#include <tinyxml2.h>
#include <zip.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <system_error>

#include "busride/chain/chain.hpp"
#include "busride/common/error.hpp"
#include "busride/fmu/slave.hpp"
#include "busride/road/road_stage.hpp"

namespace busride::fmu {
namespace fs = std::filesystem;

const std::string& check_kind(const std::string& kind) {
  static const std::vector<std::string> kinds{"road", "vehicle", "occupant", "chain"};
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
    throw common::input_error("export-fmu KIND",
                              "unknown kind '" + kind + "' (road, vehicle, occupant or chain)");
  return kind;
}

namespace {

void put_system(model_data& d, const std::string& prefix, const linear::second_order_system& s,
                const linear::output_map& out) {
  d.matrices[prefix + ".M"] = s.mass;
  d.matrices[prefix + ".C"] = s.damping;
  d.matrices[prefix + ".K"] = s.stiffness;
  d.matrices[prefix + ".G"] = s.input;
  d.matrices[prefix + ".out.C"] = out.c;
  d.matrices[prefix + ".out.D"] = out.d;
}

std::string number_text(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

}  // namespace

model_data resolve(const common::scenario& s, const std::string& kind) {
  check_kind(kind);
  common::validate(s);
  const auto models = orchestration::load_chain_models(s);
  model_data d;
  d.strings["kind"] = {kind};
  d.strings["method"] = {linear::to_string(s.method)};
  d.strings["scenario"] = {s.id};
  d.numbers["step_ns"] = static_cast<double>(s.step_ns);
  d.numbers["duration_ns"] = static_cast<double>(s.steps() * s.step_ns);
  const bool two_way = s.coupling_mode == common::coupling::two_way;
  d.numbers["two_way"] = two_way ? 1 : 0;
  d.strings["seats"] = s.seats;
  for (const auto& c : models.vehicle.contacts()) d.strings["contacts"].push_back(c.name);

  if (kind == "road" || kind == "chain") {
    // road_stage's own samples at t_k = k·h: the FMU gives the same numbers on that grid.
    road::road_stage road(s, road::contacts_of(models.vehicle.contacts()));
    Eigen::MatrixXd table(s.steps() + 1, road.size());
    Eigen::VectorXd row;
    for (common::step_index k = 0; k <= s.steps(); ++k) {
      road.sample(k, row);
      table.row(k) = row.transpose();
    }
    d.matrices["road.table"] = std::move(table);
  }
  if (kind == "vehicle" || kind == "chain") {
    // vehicle_simulator's system and read-out for the scenario's mounts.
    const auto masses =
        std::vector<double>(models.mounts.size(), orchestration::coupled_mass_kg(s, models));
    const auto system =
        two_way ? models.vehicle.with_seat_forces(models.mounts, masses) : models.vehicle.system();
    put_system(d, "vehicle", system, models.vehicle.floor_motion_outputs(models.mounts, system));
    d.strings["vehicle.dofs"] = system.dof_names;
  }
  if (kind == "occupant" || kind == "chain") {
    const auto& m = *models.occupant;
    if (!m.has_linear_systems())
      throw common::input_error("--occupant " + s.occupant,
                                "is an FMU: export-fmu carries data-file occupant models only");
    auto points = m.point_names();
    auto out = m.relative_outputs();
    // busride's importer reads seat.acc_z: a body on a rigid seat moves it with the floor.
    if (kind == "occupant" && std::find(points.begin(), points.end(), "seat") == points.end()) {
      const auto n = out.c.rows();
      linear::output_map with_seat;
      with_seat.c = Eigen::MatrixXd::Zero(n + 1, out.c.cols());
      with_seat.d = Eigen::MatrixXd::Zero(n + 1, out.d.cols());
      with_seat.c.topRows(n - 1) = out.c.topRows(n - 1);
      with_seat.d.topRows(n - 1) = out.d.topRows(n - 1);
      with_seat.d(n - 1, 0) = 1.0;
      with_seat.c.row(n) = out.c.row(n - 1);
      with_seat.d.row(n) = out.d.row(n - 1);
      out = with_seat;
      points.push_back("seat");
    }
    put_system(d, "occupant", m.relative_system(), out);
    d.strings["points"] = points;
    d.strings["occupant.name"] = {m.name()};
    d.numbers["occupant.mass_kg"] = m.translational_mass_kg();
  }
  return d;
}

std::string model_description(const model_data& d, const std::string& model_text,
                              const std::string& identifier) {
  const auto vars = variables_of(d);
  const auto& kind = d.name("kind");
  tinyxml2::XMLDocument doc;
  doc.InsertEndChild(doc.NewDeclaration("xml version=\"1.0\" encoding=\"UTF-8\""));
  auto* root = doc.NewElement("fmiModelDescription");
  doc.InsertEndChild(root);
  root->SetAttribute("fmiVersion", "2.0");
  root->SetAttribute("modelName", ("busride " + kind + " (" + d.name("scenario") + ")").c_str());
  root->SetAttribute("guid", guid_of(model_text).c_str());
  root->SetAttribute("description", ("busride's " + kind +
                                     " model as an FMI 2.0 co-simulation FMU (busride export-fmu)")
                                        .c_str());
  root->SetAttribute("generationTool",
                     "busride " BUSRIDE_VERSION " (commit " BUSRIDE_GIT_DESCRIBE ")");
  root->SetAttribute("variableNamingConvention", "flat");
  root->SetAttribute("numberOfEventIndicators", 0);

  auto* cs = root->InsertNewChildElement("CoSimulation");
  cs->SetAttribute("modelIdentifier", identifier.c_str());
  cs->SetAttribute("needsExecutionTool", false);
  cs->SetAttribute("canHandleVariableCommunicationStepSize", true);
  cs->SetAttribute("canInterpolateInputs", true);
  cs->SetAttribute("maxOutputDerivativeOrder", 0);
  cs->SetAttribute("canRunAsynchronuously", false);
  cs->SetAttribute("canBeInstantiatedOnlyOncePerProcess", false);
  cs->SetAttribute("canNotUseMemoryManagementFunctions", true);
  cs->SetAttribute("canGetAndSetFMUstate", true);
  cs->SetAttribute("canSerializeFMUstate", true);
  cs->SetAttribute("providesDirectionalDerivative", false);

  // Only the units the variables use; exponents of the SI base units (m/s^1.75 has none whole).
  struct unit_def {
    const char* name;
    int kg, m, s;
  };
  static const unit_def units[] = {{"m", 0, 1, 0},  {"m/s", 0, 1, -1}, {"m/s2", 0, 1, -2},
                                   {"N", 1, 1, -2}, {"kg", 1, 0, 0},   {"m/s1.75", 0, 0, 0}};
  std::set<std::string> used;
  for (const auto& v : vars) used.insert(v.unit);
  auto* unit_defs = root->InsertNewChildElement("UnitDefinitions");
  for (const auto& u : units) {
    if (!used.count(u.name)) continue;
    auto* e = unit_defs->InsertNewChildElement("Unit");
    e->SetAttribute("name", u.name);
    if (std::string(u.name) == "m/s1.75") continue;
    auto* base = e->InsertNewChildElement("BaseUnit");
    if (u.kg) base->SetAttribute("kg", u.kg);
    if (u.m) base->SetAttribute("m", u.m);
    if (u.s) base->SetAttribute("s", u.s);
  }
  auto* cats = root->InsertNewChildElement("LogCategories");
  for (const auto& [name, what] : std::vector<std::pair<const char*, const char*>>{
           {"logStatusError", "a call answered fmi2Error, and why"},
           {"logStatusWarning", "a call answered fmi2Warning"},
           {"logAll", "everything"}}) {
    auto* c = cats->InsertNewChildElement("Category");
    c->SetAttribute("name", name);
    c->SetAttribute("description", what);
  }
  auto* experiment = root->InsertNewChildElement("DefaultExperiment");
  experiment->SetAttribute("startTime", "0");
  experiment->SetAttribute("stopTime", number_text(d.number("duration_ns") / 1e9).c_str());
  experiment->SetAttribute("stepSize", number_text(d.number("step_ns") / 1e9).c_str());

  auto* model_vars = root->InsertNewChildElement("ModelVariables");
  for (std::size_t i = 0; i < vars.size(); ++i) {
    const auto& v = vars[i];
    auto* sv = model_vars->InsertNewChildElement("ScalarVariable");
    sv->SetAttribute("name", v.name.c_str());
    sv->SetAttribute("valueReference", static_cast<unsigned>(i));
    if (!v.description.empty()) sv->SetAttribute("description", v.description.c_str());
    auto* real = doc.NewElement("Real");
    switch (v.kind) {
      case causality::output:
        sv->SetAttribute("causality", "output");
        sv->SetAttribute("variability", "continuous");
        break;
      case causality::input:
        sv->SetAttribute("causality", "input");
        sv->SetAttribute("variability", "continuous");
        real->SetAttribute("start", number_text(v.start).c_str());
        break;
      case causality::local:
        sv->SetAttribute("causality", "local");
        sv->SetAttribute("variability", "constant");
        sv->SetAttribute("initial", "exact");
        real->SetAttribute("start", number_text(v.start).c_str());
        break;
    }
    real->SetAttribute("unit", v.unit.c_str());
    sv->InsertEndChild(real);
  }
  auto* structure = root->InsertNewChildElement("ModelStructure");
  auto dependencies = [](const variable& v) {
    std::string deps;
    for (auto k : v.depends_on) {
      if (!deps.empty()) deps += ' ';
      deps += std::to_string(k + 1);
    }
    return deps;
  };
  // Every output, in Outputs and (initial "calculated") in InitialUnknowns, each with the inputs
  // it feeds through (an empty list: none). No continuous states are exposed: no Derivatives.
  for (const char* section : {"Outputs", "InitialUnknowns"}) {
    auto* list = structure->InsertNewChildElement(section);
    for (std::size_t i = 0; i < vars.size(); ++i) {
      if (vars[i].kind != causality::output) continue;
      auto* u = list->InsertNewChildElement("Unknown");
      u->SetAttribute("index", static_cast<unsigned>(i + 1));
      u->SetAttribute("dependencies", dependencies(vars[i]).c_str());
    }
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

fs::path runtime_library() {
  if (const char* env = std::getenv("BUSRIDE_FMU_RUNTIME"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed =
        (exe.parent_path() / BUSRIDE_INSTALLED_FMU_RUNTIME).lexically_normal();
    if (fs::is_regular_file(installed, ec)) return installed;
  }
  return BUSRIDE_BUILD_FMU_RUNTIME;
}

namespace {

// Adds `data` (kept alive by the caller until zip_close) or the file at `path` as `name`.
void add_entry(zip_t* z, const std::string& name, const std::string* data, const fs::path* path,
               const fs::path& out) {
  zip_source_t* src = data ? zip_source_buffer(z, data->data(), data->size(), 0)
                           : zip_source_file(z, path->c_str(), 0, -1);
  if (!src || zip_file_add(z, name.c_str(), src, ZIP_FL_OVERWRITE | ZIP_FL_ENC_UTF_8) < 0) {
    if (src) zip_source_free(src);
    throw std::runtime_error(out.string() + ": cannot add " + name + " (" + zip_strerror(z) + ")");
  }
}

}  // namespace

export_summary export_fmu(const common::scenario& s, const std::string& kind, const fs::path& out) {
  const auto data = resolve(s, kind);
  const auto text = write_model_data(data);
  export_summary summary;
  summary.identifier = "busride_" + kind;
  const auto xml = model_description(data, text, summary.identifier);
  for (const auto& v : variables_of(data)) {
    ++summary.variables;
    summary.inputs += v.kind == causality::input;
    summary.outputs += v.kind == causality::output;
  }
  const auto library = runtime_library();
  if (!fs::is_regular_file(library))
    throw std::runtime_error("the FMU runtime library " + library.string() +
                             " is missing (build the target busride_fmu_runtime, or set "
                             "BUSRIDE_FMU_RUNTIME)");
  const fs::path partial = out.string() + ".partial";
  std::error_code ec;
  fs::remove(partial, ec);
  int err = 0;
  zip_t* z = zip_open(partial.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
  if (!z) {
    zip_error_t ze;
    zip_error_init_with_code(&ze, err);
    const std::string why = zip_error_strerror(&ze);
    zip_error_fini(&ze);
    throw std::runtime_error(out.string() + ": cannot create the archive (" + why + ")");
  }
  try {
    for (const char* dir : {"binaries/", "binaries/linux64/", "resources/"})
      if (zip_dir_add(z, dir, ZIP_FL_ENC_UTF_8) < 0)
        throw std::runtime_error(out.string() + ": cannot add " + dir + " (" + zip_strerror(z) +
                                 ")");
    add_entry(z, "modelDescription.xml", &xml, nullptr, out);
    add_entry(z, "resources/model.txt", &text, nullptr, out);
    add_entry(z, "binaries/linux64/" + summary.identifier + ".so", nullptr, &library, out);
  } catch (...) {
    zip_discard(z);
    throw;
  }
  if (zip_close(z) < 0) {
    const std::string why = zip_strerror(z);
    zip_discard(z);
    throw std::runtime_error(out.string() + ": cannot write the archive (" + why + ")");
  }
  fs::rename(partial, out);
  summary.bytes = fs::file_size(out);
  return summary;
}

}  // namespace busride::fmu
