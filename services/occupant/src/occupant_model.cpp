#include "busride/occupant/occupant_model.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include "busride/common/config_dir.hpp"
#include "busride/common/error.hpp"
#include "busride/occupant/fmu_model.hpp"
#include "busride/occupant/lumped_model.hpp"
#include "busride/occupant/occupant_simulator.hpp"

namespace busride::occupant {
namespace {

std::filesystem::path config_dir() {
  return common::config_dir();
}

bool looks_like_path(const std::string& s) {
  const std::filesystem::path p(s);
  return s.find('/') != std::string::npos || p.has_extension();
}

}  // namespace

int point_index(const occupant_model& model, const std::string& point) {
  const auto& names = model.point_names();
  const auto found = std::find(names.begin(), names.end(), point);
  if (found == names.end())
    throw std::out_of_range("occupant model '" + model.name() + "' has no point '" + point + "'");
  return static_cast<int>(found - names.begin());
}

std::vector<std::string> available_occupant_models() {
  std::vector<std::string> names;
  const auto dir = config_dir() / "occupants";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
    if (entry.path().extension() == ".textproto") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::unique_ptr<seat_dynamics> occupant_model::make_seat(linear::integrator method,
                                                         common::time_ns step,
                                                         input_mode mode) const {
  return std::make_unique<occupant_simulator>(*this, method, step, mode);
}

double occupant_model::translational_mass_kg() const {
  return absolute_system().mass.sum();  // 1ᵀ M 1
}

std::unique_ptr<occupant_model> load_occupant_model(const std::string& name_or_path) {
  if (name_or_path.empty()) throw common::input_error("occupant model", "empty model name or path");
  std::filesystem::path path(name_or_path);
  if (path.extension() == ".fmu") return fmu_model::load(path);
  if (!looks_like_path(name_or_path)) {
    path = config_dir() / "occupants" / (name_or_path + ".textproto");
    if (!std::filesystem::exists(path)) {
      std::string known;
      for (const auto& n : available_occupant_models()) known += (known.empty() ? "" : ", ") + n;
      throw common::input_error(path.string(), "unknown occupant model '" + name_or_path +
                                                   "' (available: " + known + ")");
    }
  }
  return std::make_unique<lumped_model>(lumped_model::from_file(path));
}

}  // namespace busride::occupant
