// busride fem-modes: the elastic modes of an FE body (configs/vehicles/fe/) by CalculiX, written
// as the modes file a flexible vehicle preset reads.
#include <fmt/format.h>

#include <iostream>
#include <string>

#include "busride/vehicle/fe_body.hpp"
#include "cli/command.hpp"

namespace {

busride::cli::runner setup_fem_modes(CLI::App& sub) {
  struct options {
    std::string body;
    std::string out;
    int modes = 0;
    std::string keep;
    bool no_static_correction = false;
  };
  auto opts = std::make_shared<options>();
  sub.add_option("DECK", opts->body,
                 "FE body: a name (configs/vehicles/fe/<name>.textproto) or a path; the "
                 "CalculiX deck is written from it")
      ->required();
  sub.add_option("--out", opts->out, "modes file to write (text format, BodyModes)")->required();
  sub.add_option("--modes", opts->modes,
                 "elastic modes to keep (default: the body's elastic_modes)")
      ->check(CLI::NonNegativeNumber);
  sub.add_flag("--no-static-correction", opts->no_static_correction,
               "leave out the residual flexibility of the modes not kept (residual_modes)");
  sub.add_option("--keep", opts->keep,
                 "folder to copy the deck (modes.inp) and ccx's outputs (.dat, .frd, log) into");
  return [opts]() {
    const auto body = busride::vehicle::fem::load_fe_body(opts->body);
    const auto modes = busride::vehicle::fem::compute_body_modes(body, opts->modes, opts->keep,
                                                                 !opts->no_static_correction);
    busride::vehicle::fem::write_body_modes(modes, opts->out);
    std::cout << fmt::format(
        "FE body {}: {:.1f} kg, CG ({:.4f}, {:.4f}, {:.4f}) m, Iy {:.0f} kg m2, Ix {:.0f} kg m2\n",
        modes.fe_body(), modes.mass_kg(), modes.cg_x_m(), modes.cg_y_m(), modes.cg_z_m(),
        modes.pitch_inertia_kg_m2(), modes.roll_inertia_kg_m2());
    std::cout << fmt::format("{:>4} {:>12} {:>14}\n", "mode", "frequency_hz", "modal_mass_kg");
    for (const auto& m : modes.modes())
      std::cout << fmt::format("{:>4} {:>12.4f} {:>14.2f}\n", m.number(), m.frequency_hz(),
                               m.modal_mass_kg());
    if (modes.residual_modes_size() > 0)
      std::cout << fmt::format(
          "static correction: {} residual pseudo-modes at {:.4f} Hz (the first mode not kept)\n",
          modes.residual_modes_size(), modes.residual_modes(0).frequency_hz());
    std::cout << "wrote " << opts->out << "\n";
    return busride::cli::exit_ok;
  };
}

const busride::cli::registration reg{
    "fem-modes", "elastic modes of an FE body by CalculiX, into a modes file", setup_fem_modes,
    "busride fem-modes county29-body --out county29-body.modes.textproto"};

}  // namespace
