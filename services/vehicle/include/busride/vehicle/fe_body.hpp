#pragma once
// A flexible vehicle body from a finite-element beam model: CalculiX (`ccx`) decks written from
// the FeBody data (configs/schema/fe_body.proto), ccx run in a private temporary folder, its
// .dat output parsed into frequencies and mode shapes, and the modes file a flexible vehicle
// preset reads. Every failure throws common::input_error naming the file (and line) at fault.
// This part does not depend on vehicle_model (vehicle_model reads the modes file through it);
// the FRFs comparing the FE body with a vehicle_model are in fe_frf.hpp.
#include <Eigen/Dense>

#include <complex>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "fe_body.pb.h"

namespace busride::vehicle::fem {

// An FE body: a preset name (configs/vehicles/fe/<name>.textproto) or a path. Validated: unique
// node names, members between known distinct nodes with known sections, positive properties.
config::FeBody load_fe_body(const std::string& name_or_path);
// Throws input_error (naming `where`) when the body is inconsistent.
void validate_fe_body(const config::FeBody& body, const std::string& where);

struct mass_properties {
  double mass_kg = 0, cg_x_m = 0, cg_y_m = 0, cg_z_m = 0;
  double pitch_inertia_kg_m2 = 0, roll_inertia_kg_m2 = 0;  // about the CG (y and x axes)
};
// Beams as uniform rods (their own m·L²/12 included) plus the lumped masses.
mass_properties compute_mass_properties(const config::FeBody& body);

// A ccx deck and how its node numbers map to the body's named nodes.
struct deck {
  std::string text;
  std::map<std::string, int> node_number;  // named node -> ccx node number
  int nodes = 0;                           // ccx nodes in all (named + beam interior nodes)
  int elements = 0;                        // ccx elements in all (beams + masses)
};
// The free body with `frequencies` eigenmodes requested (*FREQUENCY) and *NODE PRINT of the
// mount nodes (NSET MOUNTS).
deck frequency_deck(const config::FeBody& body, int frequencies);
// The model part only (nodes, elements, sections, masses, NSET MOUNTS), for decks that add
// more; `structural_damping` > 0 adds *DAMPING, STRUCTURAL to every material, whose Young's
// moduli are multiplied by `modulus_factor`.
deck model_deck(const config::FeBody& body, double structural_damping = 0.0,
                double modulus_factor = 1.0);

// Runs `ccx` (env BUSRIDE_CCX overrides the executable) on `deck_text` as job `job` in a new
// temporary folder that is removed afterwards, and returns the .dat file's text. When
// `keep_dir` is not empty, the deck and every output are copied there first. Throws
// input_error with the tail of ccx's log when ccx is missing, fails or writes no .dat.
std::string run_ccx(const std::string& deck_text, const std::string& job,
                    const std::filesystem::path& keep_dir = {});
// The same, returning the text of the files job.<extension> it wrote (an error names one that
// is missing).
std::map<std::string, std::string> run_ccx_outputs(const std::string& deck_text,
                                                   const std::string& job,
                                                   const std::vector<std::string>& extensions,
                                                   const std::filesystem::path& keep_dir = {});

// Eigenvalue table and displacement blocks of a *FREQUENCY .dat (`where` names it in errors).
struct frequency_result {
  std::vector<double> frequency_hz;                          // per mode, as printed
  std::vector<std::map<int, Eigen::Vector3d>> displacement;  // per mode: node -> (ux, uy, uz)
};
frequency_result parse_frequency_dat(const std::string& dat, const std::string& where);

// Runs the frequency analysis of `body` and returns its modes file: the six rigid-body modes
// dropped (checked to be near 0 Hz), shapes at the mount nodes scaled to a largest mount
// displacement of 1 with their modal mass. `elastic_modes` 0: the body's own count.
// With `static_correction`, the residual flexibility of the modes not kept is added as
// pseudo-modes (BodyModes.residual_modes; see there).
config::BodyModes compute_body_modes(const config::FeBody& body, int elastic_modes = 0,
                                     const std::filesystem::path& keep_dir = {},
                                     bool static_correction = true);

// Text-format modes file; writes are checked (input_error naming the path on failure).
void write_body_modes(const config::BodyModes& modes, const std::filesystem::path& path);
config::BodyModes load_body_modes(const std::filesystem::path& path);

// Frequencies of a *STEADY STATE DYNAMICS .dat: per frequency, node -> complex (ux, uy, uz).
struct harmonic_result {
  std::vector<double> frequency_hz;
  std::vector<std::map<int, Eigen::Vector3cd>> displacement;
};
harmonic_result parse_steady_state_dat(const std::string& dat, const std::string& where);

}  // namespace busride::vehicle::fem
