// busride occupant-response: an occupant model's biodynamic response as a shaker test measures it
// (apparent mass, driving-point impedance, seat-to-head transmissibility) and the STHT's
// distance from the ISO 5982:2001 idealized mean. The physics is in the occupant library
// (busride/occupant/biodynamic_response.hpp); this file reads options and writes results.
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "busride/common/error.hpp"
#include "busride/linear/linear_system.hpp"
#include "busride/occupant/biodynamic_response.hpp"
#include "busride/occupant/occupant_model.hpp"
#include "busride/report/gnuplot.hpp"
#include "cli/command.hpp"
#include "cli/json_output.hpp"

namespace {

namespace fs = std::filesystem;
using busride::occupant::biodynamic_response;

struct options {
  std::string occupant;
  bool json = false;
  std::string csv;
  std::string plot;
  double f_min_hz = busride::occupant::iso5982_min_hz;
  double f_max_hz = busride::occupant::iso5982_max_hz;
  double step_hz = 0.1;
};

struct columns {
  std::vector<double> am_mag, am_phase, z_mag, z_phase, stht_mag, stht_phase;
};

std::vector<double> magnitudes(const std::vector<std::complex<double>>& v) {
  std::vector<double> out;
  for (const auto& x : v) out.push_back(std::abs(x));
  return out;
}

columns columns_of(const biodynamic_response& r) {
  using busride::occupant::unwrapped_phase_deg;
  return {magnitudes(r.apparent_mass_kg),
          unwrapped_phase_deg(r.apparent_mass_kg),
          magnitudes(r.impedance_n_s_per_m),
          unwrapped_phase_deg(r.impedance_n_s_per_m),
          magnitudes(r.stht),
          unwrapped_phase_deg(r.stht)};
}

bool inside_iso_band(double f) {
  return f >= busride::occupant::iso5982_min_hz && f <= busride::occupant::iso5982_max_hz;
}

busride::cli::json json_pair(const std::vector<double>& magnitude,
                             const std::vector<double>& phase) {
  return {{"magnitude", busride::cli::numbers(magnitude)},
          {"phase_deg", busride::cli::numbers(phase)}};
}

void write_csv(const fs::path& path, const biodynamic_response& r, const columns& c) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw busride::common::input_error("--csv " + path.string(), "cannot open for writing");
  out << "frequency_hz,apparent_mass_magnitude_kg,apparent_mass_phase_deg,"
         "impedance_magnitude_n_s_per_m,impedance_phase_deg,stht_magnitude,stht_phase_deg,"
         "iso5982_stht_magnitude,iso5982_stht_phase_deg\n";
  for (std::size_t i = 0; i < r.frequency_hz.size(); ++i) {
    const double f = r.frequency_hz[i];
    out << fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},", f, c.am_mag[i],
                       c.am_phase[i], c.z_mag[i], c.z_phase[i], c.stht_mag[i], c.stht_phase[i]);
    // Outside 0.5–20 Hz the standard gives no idealized value: the cells stay empty.
    if (inside_iso_band(f)) {
      const auto iso = busride::occupant::iso5982_stht_mean(f);
      out << fmt::format("{:.9g},{:.9g}", std::abs(iso), std::arg(iso) * 180.0 / std::numbers::pi);
    } else {
      out << ",";
    }
    out << "\n";
  }
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// One PNG with six panels: magnitude and phase of apparent mass, impedance and STHT (with the
// ISO 5982 mean). Rendered in a scratch folder so that only the PNG lands next to the user's
// files.
void write_plot(const fs::path& png, const biodynamic_response& r, const columns& c) {
  if (png.extension() != ".png")
    throw busride::common::input_error("--plot " + png.string(), "the plot must be a .png file");
  const fs::path parent = png.parent_path().empty() ? fs::path(".") : png.parent_path();
  if (!fs::is_directory(parent))
    throw busride::common::input_error("--plot " + png.string(),
                                       "folder " + parent.string() + " does not exist");
  // Removed however the rendering ends.
  struct scratch_dir {
    fs::path path = fs::temp_directory_path() / fmt::format("busride-occupant-plot-{}", ::getpid());
    scratch_dir() { fs::create_directories(path); }
    ~scratch_dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  } const scratch_folder;
  const fs::path& scratch = scratch_folder.path;
  std::string dat;
  for (std::size_t i = 0; i < r.frequency_hz.size(); ++i) {
    const double f = r.frequency_hz[i];
    dat += fmt::format("{:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}", f, c.am_mag[i],
                       c.am_phase[i], c.z_mag[i], c.z_phase[i], c.stht_mag[i], c.stht_phase[i]);
    if (inside_iso_band(f)) {
      const auto iso = busride::occupant::iso5982_stht_mean(f);
      dat +=
          fmt::format(" {:.9g} {:.9g}\n", std::abs(iso), std::arg(iso) * 180.0 / std::numbers::pi);
    } else {
      dat += " ? ?\n";
    }
  }
  const fs::path data = scratch / "response.dat";
  busride::orchestration::write_text_file(data, dat);
  using busride::orchestration::gnuplot_quote;
  const std::string d = gnuplot_quote(data.string());
  auto panel = [&](const std::string& title, const std::string& ylabel, int column,
                   const std::string& extra) {
    return fmt::format(
        "set title {}\nset ylabel {}\nplot {} using 1:{} with lines lw 2 title {}{}\n",
        gnuplot_quote(title), gnuplot_quote(ylabel), d, column, gnuplot_quote(r.occupant), extra);
  };
  const std::string iso_mag = ", " + d + " using 1:8 with lines dt 2 lw 2 title 'ISO 5982 mean'";
  const std::string iso_phase = ", " + d + " using 1:9 with lines dt 2 lw 2 title 'ISO 5982 mean'";
  const std::string script =
      "set datafile missing '?'\nset grid\nset key top right\nset xlabel 'frequency (Hz)'\n" +
      fmt::format("set multiplot layout 3,2 title {}\n",
                  gnuplot_quote(fmt::format(
                      "{}: biodynamic response (driving point: {})", r.occupant,
                      r.stht_base == "seat" ? "floor, seat included" : "rigid seat surface"))) +
      panel("apparent mass", "kg", 2, "") + panel("apparent mass phase", "deg", 3, "") +
      panel("driving-point impedance", "N s/m", 4, "") + panel("impedance phase", "deg", 5, "") +
      panel("seat-to-head transmissibility", "-", 6, iso_mag) +
      panel("STHT phase", "deg", 7, iso_phase) + "unset multiplot\n";
  const auto rendered =
      busride::orchestration::render_plots(scratch, {{"response.png", "response", script}});
  fs::copy_file(rendered.front(), png, fs::copy_options::overwrite_existing);
}

// A full disk or a closed pipe on standard output is a failure, not a success.
int finish_standard_output() {
  std::cout.flush();
  if (!std::cout) throw std::runtime_error("standard output: write failed");
  return busride::cli::exit_ok;
}

busride::cli::runner setup_occupant_response(CLI::App& sub) {
  auto opts = std::make_shared<options>();
  sub.footer(
      "Driving point. A body on a rigid seat (the literature's models: rigid_seat in the file) is "
      "driven at the seat surface, and the STHT is head over the seat surface. A model that "
      "includes its seat (a 'seat' point: source-4dof, rigid-passenger) is driven at the floor "
      "under the seat mount: its apparent mass includes the seat mass, and its STHT is head "
      "over the seat point. Apparent mass = force on the occupant / driving-point acceleration; "
      "impedance = force / driving-point velocity = j*omega * apparent mass. The ISO 5982:2001 "
      "distance is the r.m.s. over the frequencies inside 0.5-20 Hz of |STHT - H_iso| (complex), "
      "with the magnitude-only distance beside it. Models: data files (lumped masses and links), "
      "from their matrices; FMUs (.fmu), measured by simulating them at each frequency.");
  sub.add_option(
         "--occupant", opts->occupant,
         "occupant model: a name in configs/occupants, a .textproto/.json file or an FMI 2.0 .fmu")
      ->required();
  sub.add_flag("--json", opts->json, "print the response as JSON instead of a summary");
  sub.add_option("--csv", opts->csv,
                 "write frequency, magnitudes and phases (and the ISO 5982 mean) to this CSV");
  sub.add_option("--plot", opts->plot, "write magnitude and phase plots to this PNG (gnuplot)");
  sub.add_option("--f-min-hz", opts->f_min_hz, "lowest frequency (default 0.5)");
  sub.add_option("--f-max-hz", opts->f_max_hz, "highest frequency (default 20)");
  sub.add_option("--step-hz", opts->step_hz, "frequency step (default 0.1)");
  return [opts]() {
    using namespace busride;
    const auto model = occupant::load_occupant_model(opts->occupant);
    const auto grid = occupant::frequency_grid(opts->f_min_hz, opts->f_max_hz, opts->step_hz);
    const auto r = occupant::compute_biodynamic_response(*model, grid);
    const auto c = columns_of(r);
    const auto distance = occupant::iso5982_stht_distance(r);
    const auto am_peak = occupant::magnitude_peak(r.frequency_hz, r.apparent_mass_kg);
    const auto stht_peak = occupant::magnitude_peak(r.frequency_hz, r.stht);
    // The seat's own transmissibility (seat over floor), where the model has its seat: refined
    // between the grid's frequencies for a linear model, the grid's best for an FMU.
    std::optional<occupant::response_peak> seat_peak;
    if (!r.seat_transmissibility.empty())
      seat_peak = model->has_linear_systems()
                      ? occupant::seat_transmissibility_peak(*model, r.frequency_hz.front(),
                                                             r.frequency_hz.back())
                      : occupant::magnitude_peak(r.frequency_hz, r.seat_transmissibility);
    // An FMU has no matrices to take modes from: its list stays empty.
    const auto modes = model->has_linear_systems()
                           ? linear::modal_analysis(model->relative_system())
                           : std::vector<linear::mode>{};
    if (!opts->csv.empty()) write_csv(opts->csv, r, c);
    if (!opts->plot.empty()) write_plot(opts->plot, r, c);

    if (opts->json) {
      using cli::json;
      using cli::num;
      json modes_json = json::array();
      for (const auto& m : modes)
        modes_json.push_back({{"undamped_frequency_hz", num(m.undamped_frequency_hz)},
                              {"damping_ratio", num(m.damping_ratio)}});
      json seat_json = nullptr;
      if (seat_peak)
        seat_json = {{"frequency_hz", num(seat_peak->frequency_hz)},
                     {"magnitude", num(seat_peak->magnitude)}};
      std::cout << cli::json_line(
          {{"occupant", r.occupant},
           {"total_mass_kg", num(r.total_mass_kg)},
           {"driving_point", r.driving_point},
           {"stht_base", r.stht_base},
           {"frequency_hz", cli::numbers(r.frequency_hz)},
           {"apparent_mass_kg", json_pair(c.am_mag, c.am_phase)},
           {"impedance_n_s_per_m", json_pair(c.z_mag, c.z_phase)},
           {"stht", json_pair(c.stht_mag, c.stht_phase)},
           {"iso5982_stht_rms_distance", num(distance.complex_rms)},
           {"iso5982_stht_rms_magnitude_distance", num(distance.magnitude_rms)},
           {"iso5982_points", distance.points},
           {"iso5982_reference", occupant::iso5982_stht_source},
           {"apparent_mass_peak",
            {{"frequency_hz", num(am_peak.frequency_hz)},
             {"magnitude_kg", num(am_peak.magnitude)}}},
           {"stht_peak",
            {{"frequency_hz", num(stht_peak.frequency_hz)},
             {"magnitude", num(stht_peak.magnitude)}}},
           {"modes", std::move(modes_json)},
           {"seat_transmissibility_peak", std::move(seat_json)}});
      return finish_standard_output();
    }

    std::cout << fmt::format("occupant {}: total mass {:.4g} kg\n", r.occupant, r.total_mass_kg);
    std::cout << "driving point: " << r.driving_point << "\n";
    std::cout << "modes (relative to the driving point):";
    if (modes.empty()) std::cout << " not available (an FMU: no matrices)";
    for (const auto& m : modes)
      std::cout << fmt::format(" {:.3f} Hz (zeta {:.3f})", m.undamped_frequency_hz,
                               m.damping_ratio);
    std::cout << "\n";
    std::cout << fmt::format(
        "apparent mass peak {:.4g} kg ({:.3f} x total) at {:.3g} Hz; STHT peak {:.4g} at {:.3g} "
        "Hz\n",
        am_peak.magnitude, am_peak.magnitude / r.total_mass_kg, am_peak.frequency_hz,
        stht_peak.magnitude, stht_peak.frequency_hz);
    if (seat_peak)
      std::cout << fmt::format("seat transmissibility (seat over floor) peak {:.4g} at {:.4g} Hz\n",
                               seat_peak->magnitude, seat_peak->frequency_hz);
    if (distance.points > 0)
      std::cout << fmt::format(
          "ISO 5982:2001 STHT distance (r.m.s. over {} frequencies in 0.5-20 Hz): {:.4f} "
          "complex, {:.4f} magnitude only\n",
          distance.points, distance.complex_rms, distance.magnitude_rms);
    else
      std::cout << "ISO 5982:2001 STHT distance: none (no frequency inside 0.5-20 Hz)\n";
    std::cout << "ISO 5982 reference: " << occupant::iso5982_stht_source << "\n";
    std::cout << fmt::format("{:>8} {:>10} {:>9} {:>12} {:>9} {:>8} {:>9}\n", "f_hz", "|M| kg",
                             "M deg", "|Z| N s/m", "Z deg", "|STHT|", "STHT deg");
    // Whole hertz (and the first frequency) keep the table short; --csv has every frequency.
    for (std::size_t i = 0; i < r.frequency_hz.size(); ++i) {
      const double f = r.frequency_hz[i];
      if (i != 0 && std::abs(f - std::round(f)) > 0.5 * opts->step_hz * (1.0 - 1e-9)) continue;
      std::cout << fmt::format("{:>8.3f} {:>10.4g} {:>9.2f} {:>12.5g} {:>9.2f} {:>8.4f} {:>9.2f}\n",
                               f, c.am_mag[i], c.am_phase[i], c.z_mag[i], c.z_phase[i],
                               c.stht_mag[i], c.stht_phase[i]);
    }
    return finish_standard_output();
  };
}

const busride::cli::registration reg{
    "occupant-response",
    "an occupant model's apparent mass, impedance and seat-to-head transmissibility (0.5-20 Hz) "
    "against ISO 5982",
    setup_occupant_response, "busride occupant-response --occupant source-4dof"};

}  // namespace
