// busride export-fmu: a scenario's road, vehicle, occupant or whole chain as an FMI 2.0
// co-simulation FMU that other masters can run (busride/fmu/export.hpp).
#include <iostream>
#include <memory>

#include "busride/fmu/export.hpp"
#include "cli/command.hpp"
#include "cli/scenario_options.hpp"

namespace busride::cli {
namespace {

struct export_options {
  std::string kind;
  scenario_cli_options scenario;
  std::string out;
};

runner setup(CLI::App& app) {
  auto o = std::make_shared<export_options>();
  app.add_option("kind", o->kind,
                 "road (outputs <contact>.z, .vel_z), vehicle (inputs the road, outputs "
                 "<seat>.floor.*), occupant (one seat, as --occupant FILE.fmu imports it) or "
                 "chain (every column of simulate, and <seat>.<point>.a_w, .vdv)")
      ->required();
  add_scenario_options(app, o->scenario);
  app.add_option("--out", o->out, "the FMU file to write (FILE.fmu)")->required();
  return [o] {
    fmu::check_kind(o->kind);
    const auto s = scenario_from_cli(o->scenario);
    const auto summary = fmu::export_fmu(s, o->kind, o->out);
    std::cout << "wrote " << o->out << ": " << o->kind << " FMU " << summary.identifier << ", "
              << summary.inputs << " inputs, " << summary.outputs << " outputs, " << summary.bytes
              << " bytes\n";
    return exit_ok;
  };
}

const registration reg{
    "export-fmu", "write a road, vehicle, occupant or chain FMU (FMI 2.0 co-simulation)", setup,
    "busride export-fmu chain --seats row3 --duration-s 2 --out chain.fmu"};

}  // namespace
}  // namespace busride::cli
