#pragma once
// Biodynamic response of a seat-occupant model in the frequency domain: apparent mass, driving-
// point mechanical impedance and seat-to-head transmissibility (STHT), as a shaker test measures
// them, and the STHT's distance from the ISO 5982:2001 idealized mean.
//
// Computed from the occupant_model interface only: from the relative-coordinate system and its
// read-outs for a linear model, and for a model without matrices (an FMU) by simulating it at
// each frequency (floor acceleration cos ωt, one seat instance per frequency) until two
// successive windows of whole periods give the same phasors to 1e-6, then reading the phasors
// by a discrete Fourier sum over the last window (see simulated_phasors).
//
// Driving point. The floor input of the model is the driving point:
//  - a body on a rigid seat (no "seat" point; the literature's models): the seat surface;
//  - a model that includes its seat (a "seat" point, e.g. source-4dof): the floor at the seat
//    mount, so the apparent mass includes the seat, and the STHT is the head over the seat point.
// Conventions: harmonic floor motion z̈ = A·e^{jωt}; the apparent mass is the force the driving
// point exerts on the occupant per unit acceleration (the static weight excluded).
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "busride/occupant/occupant_model.hpp"

namespace busride::occupant {

struct biodynamic_response {
  std::string occupant;       // model name
  std::string driving_point;  // one line saying where the force and the input act (above)
  std::string stht_base;      // the point the STHT divides by: "seat" or "floor" (rigid seat)
  // The static limit of the apparent mass (ω = 0): the whole mass the driving point carries.
  double total_mass_kg = 0.0;
  std::vector<double> frequency_hz;
  std::vector<std::complex<double>> apparent_mass_kg;     // F / z̈
  std::vector<std::complex<double>> impedance_n_s_per_m;  // F / ż = jω · apparent mass
  std::vector<std::complex<double>> stht;                 // z̈_head / z̈_base
  // A model with its seat: the seat's transmissibility z̈_seat / z̈_floor (ISO 10326-1's seat
  // response); empty for a body on a rigid seat.
  std::vector<std::complex<double>> seat_transmissibility;
};

// The steady-state phasors per unit floor acceleration cos(2πf t) of a model's outputs, in
// point_names() order then the seat force, measured by simulating one seat of it (at least 200
// samples per period and steps of at most 1 ms; the first-order hold of the input is divided
// out). Throws std::runtime_error naming the model and f when it has not settled after 120 s.
std::vector<std::complex<double>> simulated_phasors(const occupant_model& model,
                                                    double frequency_hz);

// Frequencies f_min, f_min + step, ... up to f_max (included within step/1000). Throws
// common::input_error naming the bad value when f_min <= 0, f_max < f_min, step <= 0, any is not
// finite, or the grid would exceed 100 000 points.
std::vector<double> frequency_grid(double f_min_hz, double f_max_hz, double step_hz);

// Response of `model` at each frequency (> 0, finite). Throws common::input_error naming the
// model when it has no "head" point or no "seat_force" read-out, and std::invalid_argument for a
// bad frequency.
biodynamic_response compute_biodynamic_response(const occupant_model& model,
                                                const std::vector<double>& frequency_hz);

// Phase in degrees of each value, unwrapped along the list (no jump over 180°), starting in
// (−180°, 180°].
std::vector<double> unwrapped_phase_deg(const std::vector<std::complex<double>>& values);

// ISO 5982:2001, Annex C, Table C.1: the idealized mean STHT of the seated body (adult, upright,
// no backrest; the standard states it for 0.5–20 Hz) as H(s) = K·Π(s² + A_i s + B_i) /
// Π(s² + C_i s + D_i) with s = j·f, f in hertz.
inline constexpr double iso5982_min_hz = 0.5;
inline constexpr double iso5982_max_hz = 20.0;
std::complex<double> iso5982_stht_mean(double frequency_hz);
// Where the coefficients come from and how far they were checked (printed with every distance).
extern const char* const iso5982_stht_source;

struct stht_distance {
  // RMS over the response's frequencies inside 0.5–20 Hz of |H − H_iso| (complex difference:
  // magnitude and phase) and of ||H| − |H_iso|| (magnitude only); NaN when no frequency is inside.
  double complex_rms = 0.0;
  double magnitude_rms = 0.0;
  int points = 0;  // frequencies used
};
stht_distance iso5982_stht_distance(const biodynamic_response& response);

// The largest |value| and its frequency (first one on ties); NaN when empty.
struct response_peak {
  double frequency_hz;
  double magnitude;
};
response_peak magnitude_peak(const std::vector<double>& frequency_hz,
                             const std::vector<std::complex<double>>& values);

// The peak of a linear model's seat transmissibility |z̈_seat / z̈_floor| over f_min … f_max
// (step 0.01 Hz, then refined to 1e-6 Hz by golden section about the best grid point); nullopt
// for a model on a rigid seat (no "seat" point) or without matrices (an FMU).
std::optional<response_peak> seat_transmissibility_peak(const occupant_model& model,
                                                        double f_min_hz = 0.5,
                                                        double f_max_hz = 20.0);

}  // namespace busride::occupant
