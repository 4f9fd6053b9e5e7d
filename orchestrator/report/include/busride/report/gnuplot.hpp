#pragma once
// PNG plots by gnuplot, shared by the sweep report and `busride compare --plot`: each plot is a
// gnuplot script written after `set output`; all of a folder's plots are rendered in one run.
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace busride::orchestration {

struct gnuplot_plot {
  std::string file;  // PNG name inside the plot folder
  std::string caption;
  std::string script;  // gnuplot commands after `set output`
};

// A gnuplot string literal (single quotes; a quote is doubled).
std::string gnuplot_quote(const std::string& s);

// Writes `text` to `path`; throws std::runtime_error naming the file when the write fails.
void write_text_file(const std::filesystem::path& path, const std::string& text);

// The time histories and the Welch PSDs (up to 50 Hz) of signals sampled alike at fs_hz from
// t0_s, overlaid, one named curve each: writes <stem>.time.dat and <stem>.psd.dat into `dir` and
// returns the two plots (<stem>.time.png, <stem>.psd.png). The time plot is decimated to at most
// ~4000 rows.
std::vector<gnuplot_plot> overlay_plots(const std::filesystem::path& dir, const std::string& stem,
                                        const std::string& title,
                                        const std::vector<std::string>& names,
                                        const std::vector<std::span<const double>>& signals,
                                        double fs_hz, double t0_s, const std::string& y_label);

// Renders every plot into `dir` with one gnuplot run (960×540 PNG; BUSRIDE_GNUPLOT names another
// gnuplot). Returns their paths. Throws std::runtime_error when gnuplot fails or a PNG is missing.
std::vector<std::filesystem::path> render_plots(const std::filesystem::path& dir,
                                                const std::vector<gnuplot_plot>& plots);

}  // namespace busride::orchestration
