#include "busride/report/gnuplot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "busride/common/process.hpp"
#include "busride/evaluator/spectral.hpp"

namespace busride::orchestration {

namespace fs = std::filesystem;

std::string gnuplot_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

void write_text_file(const fs::path& path, const std::string& text) {
  errno = 0;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();  // a final write that fails shows only here
  if (!out)
    throw std::runtime_error("cannot write " + path.string() + " (" +
                             std::strerror(errno ? errno : EIO) + ")");
}

std::vector<gnuplot_plot> overlay_plots(const fs::path& dir, const std::string& stem,
                                        const std::string& title,
                                        const std::vector<std::string>& names,
                                        const std::vector<std::span<const double>>& signals,
                                        double fs_hz, double t0_s, const std::string& y_label) {
  if (signals.empty() || names.size() != signals.size())
    throw std::invalid_argument("overlay_plots: one name per signal, at least one signal");
  std::size_t rows = signals.front().size();
  for (const auto& s : signals) rows = std::min(rows, s.size());
  const std::size_t stride = std::max<std::size_t>(1, rows / 4000);
  std::string dat;
  for (std::size_t r = 0; r < rows; r += stride) {
    dat += fmt::format("{:.6f}", t0_s + static_cast<double>(r) / fs_hz);
    for (const auto& s : signals) dat += fmt::format(" {:.6g}", s[r]);
    dat += "\n";
  }
  write_text_file(dir / (stem + ".time.dat"), dat);
  auto curves = [&](const std::string& data) {
    std::string cmd = "plot ";
    for (std::size_t i = 0; i < names.size(); ++i)
      cmd += fmt::format("{}{} using 1:{} with lines lw 1 title {}", i ? ", " : "",
                         gnuplot_quote((dir / data).string()), i + 2, gnuplot_quote(names[i]));
    return cmd + "\n";
  };
  std::vector<gnuplot_plot> plots;
  plots.push_back({stem + ".time.png", "Time history, " + title,
                   fmt::format("set title {}\nset xlabel 'time (s)'\nset ylabel {}\nset grid\n"
                               "set key outside right\n",
                               gnuplot_quote("Time history: " + title), gnuplot_quote(y_label)) +
                       curves(stem + ".time.dat")});

  // Welch PSD (evaluator), one-sided, (m/s²)²/Hz.
  std::vector<evaluator::psd_result> psds;
  for (const auto& s : signals) psds.push_back(evaluator::welch_psd(s.first(rows), fs_hz));
  std::string pdat;
  for (std::size_t k = 1; k < psds.front().f_hz.size(); ++k) {
    if (psds.front().f_hz[k] > 50.0) break;
    pdat += fmt::format("{:.6g}", psds.front().f_hz[k]);
    for (const auto& p : psds) pdat += fmt::format(" {:.6g}", std::max(p.psd[k], 1e-20));
    pdat += "\n";
  }
  write_text_file(dir / (stem + ".psd.dat"), pdat);
  plots.push_back(
      {stem + ".psd.png", "PSD, " + title,
       fmt::format("set title {}\nset xlabel 'frequency (Hz)'\nset ylabel 'PSD ((m/s^2)^2/Hz)'\n"
                   "set logscale xy\nset grid\nset key outside right\n",
                   gnuplot_quote(fmt::format("Welch PSD ({:.3g} Hz resolution): {}",
                                             psds.front().resolution_hz, title))) +
           curves(stem + ".psd.dat") + "unset logscale\n"});
  return plots;
}

std::vector<fs::path> render_plots(const fs::path& dir, const std::vector<gnuplot_plot>& plots) {
  const std::string png = "set terminal pngcairo noenhanced size 960,540 font 'DejaVu Sans,10'\n";
  std::string script;
  for (const auto& p : plots)
    script += png + "set output " + gnuplot_quote((dir / p.file).string()) + "\n" + p.script +
              "unset output\nreset\n";
  write_text_file(dir / "plots.gp", script);
  const char* gnuplot = std::getenv("BUSRIDE_GNUPLOT");
  // The script by path, as an argument: no shell, so no path is ever interpreted.
  common::spawn_options o;
  o.stdout_file = dir / "gnuplot.log";
  o.stderr_to_stdout = true;
  int rc = -1;
  try {
    rc = common::spawn({gnuplot && *gnuplot ? gnuplot : "gnuplot", (dir / "plots.gp").string()}, o)
             .wait();
  } catch (const std::runtime_error& e) {
    write_text_file(dir / "gnuplot.log", std::string(e.what()) + "\n");  // shown by the error below
  }
  std::vector<fs::path> out;
  for (const auto& p : plots) out.push_back(dir / p.file);
  if (rc != 0 || std::any_of(out.begin(), out.end(), [](const fs::path& p) {
        return !fs::exists(p) || fs::file_size(p) == 0;
      }))
    throw std::runtime_error("gnuplot failed (is gnuplot installed? see " +
                             (dir / "gnuplot.log").string() + ")");
  return out;
}

}  // namespace busride::orchestration
