// busride modes: natural frequencies, damping ratios and dominant DOF of a vehicle preset.
#include <fmt/format.h>

#include <iostream>
#include <string>

#include "busride/vehicle/vehicle_model.hpp"
#include "cli/command.hpp"

namespace {

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

busride::cli::runner setup_modes(CLI::App& sub) {
  struct options {
    std::string preset;
    bool json = false;
  };
  auto opts = std::make_shared<options>();
  sub.add_option("--preset", opts->preset,
                 "vehicle preset (configs/vehicles/<name>.textproto) or a path")
      ->required();
  sub.add_flag("--json", opts->json, "print {\"modes\":[...]} instead of a table");
  return [opts]() {
    const auto model = busride::vehicle::vehicle_model::load(opts->preset);
    // Warnings go to stderr so the table or JSON on stdout stays machine-readable.
    for (const auto& w : model.warnings()) std::cerr << "warning: " << w << "\n";
    const auto modes = model.modes();
    const auto& names = model.system().dof_names;
    if (opts->json) {
      std::cout << "{\"vehicle\":\"" << json_escape(model.name()) << "\",\"modes\":[";
      for (std::size_t i = 0; i < modes.size(); ++i) {
        const auto& m = modes[i].mode;
        std::cout << (i ? "," : "")
                  << fmt::format(
                         "{{\"frequency_hz\":{:.9g},\"undamped_frequency_hz\":{:.9g},"
                         "\"damping_ratio\":{:.9g},\"dominant_dof\":\"{}\",\"shape\":{{",
                         m.frequency_hz, m.undamped_frequency_hz, m.damping_ratio,
                         json_escape(modes[i].dominant_dof));
        for (int d = 0; d < m.shape.size(); ++d)
          std::cout << (d ? "," : "")
                    << fmt::format("\"{}\":{:.6g}", json_escape(names[d]), m.shape(d).real());
        std::cout << "}}";
      }
      std::cout << fmt::format(
          "],\"qcvn_09_2015\":{{\"rule\":\"sprung-mass natural frequency at "
          "full load <= {} Hz\",\"checks\":[",
          busride::vehicle::qcvn_09_sprung_limit_hz);
      const auto checks = model.sprung_frequency_checks();
      for (std::size_t i = 0; i < checks.size(); ++i)
        std::cout << (i ? "," : "")
                  << fmt::format(
                         "{{\"dof\":\"{}\",\"undamped_frequency_hz\":{:.9g},\"verdict\":\"{}\"}}",
                         json_escape(checks[i].dof), checks[i].frequency_hz,
                         checks[i].pass ? "pass" : "fail");
      std::cout << "]}";
      if (model.flexible()) {
        std::cout << ",\"elastic_modes\":{\"modes_file\":\"" << json_escape(model.modes_file())
                  << "\",\"modes\":[";
        const auto& em = model.elastic_modes();
        for (std::size_t i = 0; i < em.size(); ++i)
          std::cout << (i ? "," : "")
                    << fmt::format(
                           "{{\"dof\":\"{}\",\"fe_mode\":{},\"frequency_hz\":{:.9g},"
                           "\"modal_mass_kg\":{:.9g},\"damping_ratio\":{:.9g},"
                           "\"static_correction\":{}}}",
                           json_escape(names[static_cast<std::size_t>(model.rigid_dofs()) + i]),
                           em[i].number, em[i].frequency_hz, em[i].modal_mass_kg,
                           em[i].damping_ratio, em[i].static_correction ? "true" : "false");
        std::cout << "]}";
      }
      std::cout << "}\n";
      return busride::cli::exit_ok;
    }
    std::cout << fmt::format("vehicle {} ({} DOF)\n", model.name(), model.system().dofs());
    std::cout << fmt::format("{:>4} {:>14} {:>16} {:>13}  {}\n", "mode", "frequency_hz",
                             "undamped_hz", "damping_ratio", "dominant_dof");
    for (std::size_t i = 0; i < modes.size(); ++i) {
      const auto& m = modes[i].mode;
      std::cout << fmt::format("{:>4} {:>14.4f} {:>16.4f} {:>13.4f}  {}\n", i + 1, m.frequency_hz,
                               m.undamped_frequency_hz, m.damping_ratio, modes[i].dominant_dof);
    }
    if (model.flexible()) {
      // The body's own elastic modes (free body, from its FE model) before they meet the
      // suspension; the table above has the modes of the whole vehicle.
      std::cout << fmt::format("elastic modes of the free body ({}):\n", model.modes_file());
      std::cout << fmt::format("{:>4} {:<16} {:>7} {:>14} {:>15} {:>13}\n", "", "dof", "fe_mode",
                               "frequency_hz", "modal_mass_kg", "damping_ratio");
      const auto& em = model.elastic_modes();
      for (std::size_t i = 0; i < em.size(); ++i)
        std::cout << fmt::format("{:>4} {:<16} {:>7} {:>14.4f} {:>15.1f} {:>13.4f}\n", i + 1,
                                 names[static_cast<std::size_t>(model.rigid_dofs()) + i],
                                 em[i].number, em[i].frequency_hz, em[i].modal_mass_kg,
                                 em[i].damping_ratio);
      if (!em.empty() && em.back().static_correction)
        std::cout << "  (the .static DOFs: the static correction of the modes not kept, their "
                     "residual flexibility as pseudo-modes at the first mode not kept)\n";
    }
    std::cout << fmt::format(
        "QCVN 09:2015/BGTVT, sprung-mass natural frequency at full load <= {} Hz (undamped):\n",
        busride::vehicle::qcvn_09_sprung_limit_hz);
    for (const auto& c : model.sprung_frequency_checks())
      std::cout << fmt::format("  {:<16} {:>7.3f} Hz  {}\n", c.dof, c.frequency_hz,
                               c.pass ? "pass" : "FAIL");
    return busride::cli::exit_ok;
  };
}

const busride::cli::registration reg{"modes", "natural frequencies and damping of a vehicle",
                                     setup_modes, "busride modes --preset county29"};

}  // namespace
