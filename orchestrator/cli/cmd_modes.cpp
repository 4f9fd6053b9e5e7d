// busride modes: natural frequencies, damping ratios and dominant DOF of a vehicle preset.
#include <fmt/format.h>

#include <iostream>
#include <string>

#include "busride/occupant/biodynamic_response.hpp"
#include "busride/occupant/occupant_model.hpp"
#include "busride/vehicle/vehicle_model.hpp"
#include "cli/command.hpp"
#include "cli/json_output.hpp"

namespace {

busride::cli::runner setup_modes(CLI::App& sub) {
  struct options {
    std::string preset;
    std::string occupant = "source-4dof";
    bool json = false;
  };
  auto opts = std::make_shared<options>();
  sub.add_option("--preset", opts->preset,
                 "vehicle preset (configs/vehicles/<name>.textproto) or a path")
      ->required();
  sub.add_flag("--json", opts->json, "print {\"modes\":[...]} instead of a table");
  sub.add_option("--occupant", opts->occupant,
                 "occupant model whose seat transmissibility peak (seat over floor, 0.5-20 Hz) "
                 "is reported beside the vehicle's modes")
      ->capture_default_str();
  return [opts]() {
    const auto model = busride::vehicle::vehicle_model::load(opts->preset);
    // Warnings go to stderr so the table or JSON on stdout stays machine-readable.
    for (const auto& w : model.warnings()) std::cerr << "warning: " << w << "\n";
    const auto modes = model.modes();
    const auto occupant = busride::occupant::load_occupant_model(opts->occupant);
    const auto seat_peak = busride::occupant::seat_transmissibility_peak(*occupant);
    const auto& names = model.system().dof_names;
    if (opts->json) {
      using busride::cli::json;
      using busride::cli::num;
      json json_modes = json::array();
      for (const auto& dm : modes) {
        const auto& m = dm.mode;
        json shape = json::object();
        for (int d = 0; d < m.shape.size(); ++d)
          shape[names[static_cast<std::size_t>(d)]] = num(m.shape(d).real());
        json_modes.push_back({{"frequency_hz", num(m.frequency_hz)},
                              {"undamped_frequency_hz", num(m.undamped_frequency_hz)},
                              {"damping_ratio", num(m.damping_ratio)},
                              {"dominant_dof", dm.dominant_dof},
                              {"shape", std::move(shape)}});
      }
      json checks = json::array();
      for (const auto& c : model.sprung_frequency_checks())
        checks.push_back({{"dof", c.dof},
                          {"undamped_frequency_hz", num(c.frequency_hz)},
                          {"verdict", c.pass ? "pass" : "fail"}});
      json doc = {{"vehicle", model.name()},
                  {"modes", std::move(json_modes)},
                  {"qcvn_09_2015",
                   {{"rule", fmt::format("sprung-mass natural frequency at full load <= {} Hz",
                                         busride::vehicle::qcvn_09_sprung_limit_hz)},
                    {"checks", std::move(checks)}}}};
      if (model.flexible()) {
        json elastic = json::array();
        const auto& em = model.elastic_modes();
        for (std::size_t i = 0; i < em.size(); ++i)
          elastic.push_back({{"dof", names[static_cast<std::size_t>(model.rigid_dofs()) + i]},
                             {"fe_mode", em[i].number},
                             {"frequency_hz", num(em[i].frequency_hz)},
                             {"modal_mass_kg", num(em[i].modal_mass_kg)},
                             {"damping_ratio", num(em[i].damping_ratio)},
                             {"static_correction", em[i].static_correction}});
        doc["elastic_modes"] = {{"modes_file", model.modes_file()}, {"modes", std::move(elastic)}};
      }
      doc["seat_transmissibility"] = seat_peak
                                         ? json{{"occupant", occupant->name()},
                                                {"peak_frequency_hz", num(seat_peak->frequency_hz)},
                                                {"peak_magnitude", num(seat_peak->magnitude)}}
                                         : json{{"occupant", occupant->name()},
                                                {"peak_frequency_hz", nullptr},
                                                {"peak_magnitude", nullptr}};
      std::cout << busride::cli::json_line(doc);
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
    if (seat_peak)
      std::cout << fmt::format(
          "seat transmissibility of occupant {} (seat over floor): peak {:.4g} at {:.4g} Hz\n",
          occupant->name(), seat_peak->magnitude, seat_peak->frequency_hz);
    else
      std::cout << fmt::format("seat transmissibility of occupant {}: none (no seat of its own)\n",
                               occupant->name());
    return busride::cli::exit_ok;
  };
}

const busride::cli::registration reg{"modes", "natural frequencies and damping of a vehicle",
                                     setup_modes, "busride modes --preset county29"};

}  // namespace
