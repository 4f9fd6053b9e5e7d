#pragma once
// Floor-acceleration FRFs of a vehicle with a flexible body: busride's own (from the
// vehicle_model) and CalculiX's (the FE body on the vehicle's suspension, modal or direct), to
// compare the two. This is the one FE part that depends on vehicle_model; the FE body itself
// (fe_body.hpp) does not, and vehicle_model uses it for the modes file.
#include <Eigen/Dense>

#include <filesystem>
#include <string>
#include <vector>

#include "busride/vehicle/fe_body.hpp"
#include "busride/vehicle/vehicle_model.hpp"

namespace busride::vehicle::fem {

// Vertical floor acceleration (m/s² per m of road displacement at `contact`) at each mount, per
// frequency, from busride's model: a = −ω² gᵀ (H_z + jω H_ż), g = mount_gradient.
Eigen::MatrixXcd floor_acceleration_frf(const vehicle_model& model,
                                        const std::vector<seat_mount>& mounts,
                                        const std::string& contact,
                                        const std::vector<double>& frequency_hz);

// The same FRF computed by CalculiX from the FE body on the vehicle's suspension: the FE beams
// and masses of `body`; every other body of `vehicle` (rigid, HEAVE and ROLL: an axle) as a
// stiff beam along y with half its mass at ±√(I/m) from its centre; each element as a SPRINGA
// and a DASHPOTA between its end points (road contacts fixed); each anti-roll bar through a
// rocker beam (see the deck's comments); the body's elastic damping as material structural
// damping 2ζ (its free modes' loss factor). A *FREQUENCY step (`coupled_modes` modes of the
// whole vehicle) is followed by *STEADY STATE DYNAMICS steps, loaded by the tyre forces
// k·z_road of a unit road displacement (the tyre damping enters as the factor 1 + jω c/k, the
// same for every tyre on `contact`). A step [lower, upper] with `points` lets ccx place its
// points between the eigenfrequencies in the range; lower = upper gives that frequency alone.
struct frequency_step {
  double lower_hz = 0, upper_hz = 0;
  int points = 1;
};
struct harmonic_frf {
  std::vector<double> vehicle_mode_hz;  // undamped modes of the whole vehicle (*FREQUENCY)
  std::vector<double> frequency_hz;     // as ccx computed them (empty without steps)
  Eigen::MatrixXcd acceleration;        // rows: frequencies; columns: seat nodes
};
harmonic_frf calculix_floor_acceleration_frf(const config::FeBody& body,
                                             const std::string& vehicle_preset_or_path,
                                             const std::string& contact,
                                             const std::vector<std::string>& seat_nodes,
                                             const std::vector<frequency_step>& steps,
                                             int coupled_modes,
                                             const std::filesystem::path& keep_dir = {});

// The same FRF solved directly, without modal truncation, from CalculiX's own matrices of that
// vehicle deck (ccx has no direct steady-state procedure): K and M from *FREQUENCY,
// SOLVER=MATRIXSTORAGE; the dashpots' C as what turning each dashpot into a spring of stiffness
// s·c adds to K, over s; the body's structural damping η = 2ζ as iη times what doubling the
// body's moduli adds (K_body); flexible_body.stiffness_proportional_damping_s β as β·K_body. Then
// (K + iηK_body + iωC − ω²M) u = f per frequency by sparse LU (UMFPACK). A beam node's vertical
// motion is the mean of its section's expanded nodes, as ccx prints it.
harmonic_frf calculix_direct_floor_acceleration_frf(const config::FeBody& body,
                                                    const std::string& vehicle_preset_or_path,
                                                    const std::string& contact,
                                                    const std::vector<std::string>& seat_nodes,
                                                    const std::vector<double>& frequency_hz,
                                                    const std::filesystem::path& keep_dir = {});

}  // namespace busride::vehicle::fem
