#pragma once
// report.html of a sweep folder: PNG plots made by gnuplot (plots/*.png, referenced from the
// HTML) — time histories, Welch PSDs, the vehicle's frequency response with its modes, a seat
// map of the coach coloured by comfort — and a comfort table with the ISO 2631-1 Annex C bands.
#include <filesystem>
#include <string>
#include <vector>

#include "busride/farm/results.hpp"
#include "busride/farm/study.hpp"

namespace busride::orchestration {

// ISO 2631-1 Annex C: the colour of the mildest comfort band a_w (m/s²) falls in, as the report
// and the live monitor show it.
std::string comfort_band_colour(double a_w);

struct report_summary {
  std::filesystem::path html;
  std::vector<std::filesystem::path> plots;  // every PNG the HTML references
};

// Throws std::runtime_error when gnuplot is missing or fails (the report would lack plots).
report_summary write_report(const study& st, const config::Results& results,
                            const results_layout& layout);

// Floor displacement per unit road displacement, all wheels in phase, at a seat (x, y):
// |g_seat^T (K − ω²M + jωC)^-1 G u| with u = [1 per contact, jω per contact].
std::vector<double> floor_transmissibility(const std::string& vehicle, double x_m, double y_m,
                                           const std::vector<double>& f_hz);

}  // namespace busride::orchestration
