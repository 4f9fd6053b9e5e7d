// `busride analyze FILE.csv`: the source study's analyses of one record (issue 13): Welch PSD
// and spectral peaks per channel, the correlation matrix of the channels (its tables 3.10 and
// 4.3), and least-squares regression with standard errors and R² (its table 3.9). The file is
// read as `evaluate` reads it (busride/evaluator/acceleration_csv.hpp), keeping every numeric
// column (states, displacements, speeds) as written.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <sstream>

#include "busride/common/error.hpp"
#include "busride/evaluator/acceleration_csv.hpp"
#include "busride/evaluator/filters.hpp"
#include "busride/evaluator/regression.hpp"
#include "busride/evaluator/spectral.hpp"
#include "busride/evaluator/statistics.hpp"
#include "busride/report/gnuplot.hpp"
#include "cli/command.hpp"
#include "cli/json_output.hpp"

namespace busride::cli {
namespace {

namespace ev = busride::evaluator;
namespace fs = std::filesystem;
using common::input_error;

struct analyze_args {
  std::string file;
  bool psd = false, correlation = false, json = false;
  std::vector<std::string> regress;
  std::string plot_dir;
  double lowpass_hz = 0;
  bool zero_phase = false;
  std::size_t moving_average = 0;
  std::string filtered_out;
};

const ev::channel_column& channel(const ev::acceleration_table& t, const std::string& name,
                                  const std::string& option) {
  if (const auto* c = t.find(name)) return *c;
  std::string names;
  for (const auto& c : t.channels) names += (names.empty() ? "" : ", ") + c.name;
  throw input_error(option,
                    "no channel '" + name + "' in " + t.path + " (channels: " + names + ")");
}

int run_analyze(const analyze_args& a) {
  // Every numeric column: an analysis takes displacements, speeds and states too.
  ev::csv_options read;
  read.every_column = true;
  const auto table = ev::read_acceleration_csv(a.file, read);
  const bool all = !a.psd && !a.correlation && a.regress.empty();
  const bool psd = a.psd || all, correlation = a.correlation || all;
  std::vector<std::string> names;
  // The channels after the study's processing (§4.7.3): low-pass, then moving average.
  std::vector<std::vector<double>> processed;
  for (const auto& c : table.channels) {
    names.push_back(c.name);
    std::vector<double> x = c.samples;
    try {
      if (a.lowpass_hz > 0) x = ev::butterworth_lowpass(x, table.fs_hz, a.lowpass_hz, a.zero_phase);
      if (a.moving_average > 0) x = ev::moving_average(x, a.moving_average);
    } catch (const std::invalid_argument& e) {
      throw input_error(a.lowpass_hz > 0 ? "--lowpass-hz" : "--moving-average", e.what());
    }
    processed.push_back(std::move(x));
  }
  if (processed.empty()) throw input_error(a.file, "no acceleration channel to analyse");
  if (a.zero_phase && !(a.lowpass_hz > 0))
    throw input_error("--zero-phase", "applies to --lowpass-hz, which is not given");
  const std::vector<std::span<const double>> series(processed.begin(), processed.end());
  auto samples_of = [&](const ev::channel_column& c) {
    return series[static_cast<std::size_t>(&c - table.channels.data())];
  };
  if (!a.filtered_out.empty()) {
    std::string csv = "time_s";
    for (const auto& nm : names) csv += "," + nm;
    csv += "\n";
    for (std::size_t i = 0; i < table.samples; ++i) {
      csv += fmt::format("{:.9f}", table.t0_s + static_cast<double>(i) / table.fs_hz);
      for (const auto& x : processed) csv += fmt::format(",{:.17g}", x[i]);
      csv += "\n";
    }
    orchestration::write_text_file(a.filtered_out, csv);
  }

  struct regression {
    std::string y;
    ev::regression_result r;
  };
  std::vector<regression> regressions;
  for (const auto& spec : a.regress) {
    const std::string option = "--regress " + spec;
    const auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
      throw input_error(option, "expected Y=X1,X2,...");
    const auto& y = channel(table, spec.substr(0, eq), option);
    std::vector<std::span<const double>> xs;
    std::vector<std::string> xnames;
    std::stringstream list(spec.substr(eq + 1));
    for (std::string x; std::getline(list, x, ',');) {
      xs.emplace_back(samples_of(channel(table, x, option)));
      xnames.push_back(x);
    }
    try {
      regressions.push_back({y.name, ev::least_squares(samples_of(y), xs, xnames)});
    } catch (const std::invalid_argument& e) {
      throw input_error(option, e.what());
    }
  }
  std::vector<ev::psd_result> psds;
  if (psd)
    for (const auto& s : series) psds.push_back(ev::welch_psd(s, table.fs_hz));
  std::vector<double> matrix;
  if (correlation) matrix = ev::correlation_matrix(series);
  const std::size_t n = names.size();
  // Undefined figures (null in JSON, n/a in the table) are announced with the reason.
  std::vector<std::string> notes;
  for (std::size_t i = 0; i < n && correlation; ++i)
    if (!std::isfinite(matrix[i * n + i]))
      notes.push_back("correlation of '" + names[i] +
                      "' is undefined: the channel is constant (a constant has no correlation)");
  for (const auto& [y, r] : regressions)
    if (!std::isfinite(r.r2) || !std::isfinite(r.adjusted_r2) || !std::isfinite(r.residual_std))
      notes.push_back("regression of '" + y +
                      "': a figure is undefined (too few samples for its terms)");
  for (const auto& note : notes) spdlog::warn("{}: {}", a.file, note);

  if (!a.plot_dir.empty()) {
    const fs::path dir(a.plot_dir);
    fs::create_directories(dir);
    auto plots = orchestration::overlay_plots(dir, "channels", a.file, names, series, table.fs_hz,
                                              table.t0_s, "acceleration (m/s^2)");
    if (correlation) {
      std::string csv = "channel";
      for (const auto& nm : names) csv += "," + nm;
      csv += "\n";
      std::string dat;
      for (std::size_t i = 0; i < n; ++i) {
        csv += names[i];
        for (std::size_t j = 0; j < n; ++j) {
          // An undefined r is an empty cell (announced above), not "nan".
          const double v = matrix[i * n + j];
          csv += std::isfinite(v) ? fmt::format(",{:.6g}", v) : ",";
          dat += fmt::format("{}{:.6g}", j ? " " : "", matrix[i * n + j]);
        }
        csv += "\n";
        dat += "\n";
      }
      orchestration::write_text_file(dir / "correlation.csv", csv);
      orchestration::write_text_file(dir / "correlation.dat", dat);
      std::string tics;
      for (std::size_t i = 0; i < n; ++i)
        tics += fmt::format("{}{} {}", i ? ", " : "", orchestration::gnuplot_quote(names[i]), i);
      plots.push_back(
          {"correlation.png", "Correlation matrix",
           fmt::format(
               "set title 'Correlation matrix (Pearson r)'\nset cbrange [-1:1]\n"
               "set palette defined (-1 '#2166ac', 0 '#f7f7f7', 1 '#b2182b')\n"
               "set xtics ({0}) rotate by 45 right\nset ytics ({0})\nset yrange [] reverse\n"
               "plot {1} matrix with image notitle, {1} matrix using 1:2:(sprintf('%.2f', "
               "$3)) with labels notitle\n",
               tics, orchestration::gnuplot_quote((dir / "correlation.dat").string()))});
    }
    for (const auto& p : orchestration::render_plots(dir, plots))
      spdlog::info("plot {}", p.string());
  }

  std::ostringstream out;
  if (a.json) {
    json doc = {{"file", a.file},
                {"rate_hz", num(table.fs_hz)},
                {"samples", table.samples},
                {"channels", names}};
    if (psd) {
      json by_channel = json::object();
      for (std::size_t i = 0; i < n; ++i) {
        json peaks = json::array();
        for (const auto& p : ev::spectral_peaks(psds[i]))
          peaks.push_back({{"f_hz", num(p.f_hz)}, {"psd", num(p.psd)}});
        by_channel[names[i]] = {{"resolution_hz", num(psds[i].resolution_hz)},
                                {"peaks", std::move(peaks)}};
      }
      doc["psd"] = std::move(by_channel);
    }
    if (correlation) {
      json rows = json::array();
      for (std::size_t i = 0; i < n; ++i)
        rows.push_back(numbers(std::span<const double>(matrix).subspan(i * n, n)));
      doc["correlation"] = std::move(rows);
    }
    json fits = json::array();
    for (const auto& [y, r] : regressions) {
      json terms = json::array();
      for (const auto& t : r.terms)
        terms.push_back({{"name", t.name},
                         {"coefficient", num(t.coefficient)},
                         {"standard_error", num(t.standard_error)}});
      fits.push_back({{"y", y},
                      {"terms", std::move(terms)},
                      {"r2", num(r.r2)},
                      {"adjusted_r2", num(r.adjusted_r2)},
                      {"residual_std", num(r.residual_std)},
                      {"samples", r.samples}});
    }
    doc["regressions"] = std::move(fits);
    doc["notes"] = notes;
    out << json_line(doc);
  } else {
    out << fmt::format("{}: {} samples at {:.6g} Hz\n", a.file, table.samples, table.fs_hz);
    if (psd)
      for (std::size_t i = 0; i < n; ++i) {
        out << fmt::format("PSD {} ({:.3g} Hz resolution), peaks:", names[i],
                           psds[i].resolution_hz);
        for (const auto& pk : ev::spectral_peaks(psds[i]))
          out << fmt::format(" {:.4g} Hz ({:.3g} (m/s2)2/Hz)", pk.f_hz, pk.psd);
        out << "\n";
      }
    if (correlation) {
      out << fmt::format("{:<24}", "correlation (r)");
      for (const auto& nm : names) out << fmt::format(" {:>12.12}", nm);
      out << "\n";
      for (std::size_t i = 0; i < n; ++i) {
        out << fmt::format("{:<24}", names[i]);
        for (std::size_t j = 0; j < n; ++j)
          out << fmt::format(" {:>12}", cell(matrix[i * n + j], "{:.4f}"));
        out << "\n";
      }
    }
    for (const auto& [y, r] : regressions) {
      out << y << " =";
      for (const auto& t : r.terms)
        out << fmt::format(" {:+.6g}{} (± {:.3g})", t.coefficient,
                           t.name == "intercept" ? "" : "·" + t.name, t.standard_error);
      out << fmt::format("; R2 {}, adjusted {}, n {}\n", cell(r.r2, "{:.6f}"),
                         cell(r.adjusted_r2, "{:.6f}"), r.samples);
    }
    for (const auto& note : notes) out << "n/a: " << note << "\n";
  }
  std::cout << out.str();
  std::cout.flush();
  if (!std::cout) throw std::runtime_error("standard output: write failed");
  return exit_ok;
}

const registration reg{
    "analyze", "PSD peaks, correlation matrix and least-squares regression of one record",
    [](CLI::App& sub) -> runner {
      auto args = std::make_shared<analyze_args>();
      sub.add_option("file", args->file, "CSV (as `evaluate` reads it)")->required();
      sub.add_flag("--psd", args->psd, "Welch PSD and spectral peaks per channel");
      sub.add_flag("--correlation", args->correlation, "the channels' correlation matrix");
      sub.add_option("--regress", args->regress,
                     "Y=X1,X2,...: least squares with an intercept (repeatable)");
      sub.add_flag("--json", args->json, "print one JSON object instead of text");
      sub.add_option("--lowpass-hz", args->lowpass_hz,
                     "first filter every channel with a 4th-order Butterworth low-pass (the "
                     "study's eq. 4.3)");
      sub.add_flag("--zero-phase", args->zero_phase,
                   "run the low-pass forward and backward: no phase lag, magnitude squared");
      sub.add_option("--moving-average", args->moving_average,
                     "then a centred moving average over N samples, N odd (the study's eq. 4.4)");
      sub.add_option("--filtered-out", args->filtered_out,
                     "write the processed channels to this CSV");
      sub.add_option("--plot", args->plot_dir,
                     "folder for PNGs (time histories, PSDs, correlation heat map) and "
                     "correlation.csv");
      return [args] { return run_analyze(*args); };
    },
    "busride simulate --seats row3 --duration-s 2 --out h.csv && busride analyze h.csv --psd"};

}  // namespace
}  // namespace busride::cli
