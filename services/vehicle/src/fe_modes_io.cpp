#include <google/protobuf/text_format.h>

#include <cmath>
#include <fstream>
#include <set>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/vehicle/fe_body.hpp"

namespace busride::vehicle::fem {

using common::input_error;
namespace fs = std::filesystem;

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
}  // namespace busride::vehicle::fem
