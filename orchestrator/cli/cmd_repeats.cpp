// `busride repeats RUN1.csv RUN2.csv ...`: the convergence of repeated runs (the source study's
// §4.7.3, eq. 4.2: CV = σ/μ, "< 10 % good", with a boxplot). σ/μ of a zero-mean acceleration says
// nothing, so the CV is taken over each repeat's figures: the ISO 2631-1 a_w (Wk on z, Wd on x
// and y, as `evaluate` weights them) and the r.m.s. about the record's mean (gravity removed).
// Files are read as `evaluate` reads them; channels present in every file are compared.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "busride/common/error.hpp"
#include "busride/evaluator/acceleration_csv.hpp"
#include "busride/evaluator/metrics.hpp"
#include "busride/evaluator/statistics.hpp"
#include "busride/report/gnuplot.hpp"
#include "cli/command.hpp"
#include "cli/json_output.hpp"

namespace busride::cli {
namespace {

namespace ev = busride::evaluator;
namespace fs = std::filesystem;
using common::input_error;

struct repeats_args {
  std::vector<std::string> files;
  bool json = false;
  std::string plot_dir;
};

struct channel_repeats {
  std::string name;
  ev::weighting w;
  std::vector<double> a_w, rms;  // one per file
  ev::repeat_spread a_w_spread, rms_spread;
};

double rms_about_mean(std::span<const double> x) {
  long double mean = 0;
  for (const double v : x) mean += v;
  mean /= static_cast<long double>(x.size());
  long double ss = 0;
  for (const double v : x) ss += (v - mean) * (v - mean);
  return std::sqrt(static_cast<double>(ss / x.size()));
}

ev::repeat_spread spread(const std::vector<double>& values, const std::string& what) {
  try {
    return ev::spread_of_repeats(values);
  } catch (const std::invalid_argument& e) {
    throw input_error(what, e.what());
  }
}

int run_repeats(const repeats_args& a) {
  if (a.files.size() < 2)
    throw input_error("repeats", "needs at least two repeated runs, got " +
                                     std::to_string(a.files.size()) + " file(s)");
  std::vector<ev::acceleration_table> tables;
  for (const auto& f : a.files) tables.push_back(ev::read_acceleration_csv(f));

  std::vector<channel_repeats> channels;
  for (const auto& c : tables.front().channels) {
    bool everywhere = true;
    for (const auto& t : tables) everywhere = everywhere && t.find(c.name);
    if (!everywhere) {
      spdlog::warn("repeats: channel '{}' is not in every file; left out", c.name);
      continue;
    }
    if (c.axis != 'x' && c.axis != 'y' && c.axis != 'z')
      throw input_error(
          common::location(tables.front().path, tables.front().header_line, c.column),
          "cannot tell the axis of channel '" + c.name + "' from its name; name it ..._x/_y/_z");
    channels.push_back(
        {c.name, c.axis == 'z' ? ev::weighting::wk : ev::weighting::wd, {}, {}, {}, {}});
  }
  if (channels.empty())
    throw input_error(a.files.front(), "no acceleration channel is in every file");
  for (auto& ch : channels) {
    for (const auto& t : tables) {
      const auto& col = *t.find(ch.name);
      const auto m = ev::evaluate_channel(col.samples, t.fs_hz, ch.w);
      ch.a_w.push_back(m.a_w);
      ch.rms.push_back(rms_about_mean(col.samples));
    }
    ch.a_w_spread = spread(ch.a_w, "channel '" + ch.name + "' a_w");
    ch.rms_spread = spread(ch.rms, "channel '" + ch.name + "' r.m.s.");
  }

  if (!a.plot_dir.empty()) {
    const fs::path dir(a.plot_dir);
    fs::create_directories(dir);
    // One column per channel, one row per repeat: gnuplot draws a box per column.
    std::string dat = "#";
    for (const auto& ch : channels) dat += " " + ch.name;
    dat += "\n";
    for (std::size_t r = 0; r < a.files.size(); ++r) {
      for (std::size_t c = 0; c < channels.size(); ++c)
        dat += fmt::format("{}{:.9g}", c ? " " : "", channels[c].a_w[r]);
      dat += "\n";
    }
    orchestration::write_text_file(dir / "repeats.dat", dat);
    std::string tics, curves;
    for (std::size_t c = 0; c < channels.size(); ++c) {
      tics += fmt::format("{}{} {}", c ? ", " : "", orchestration::gnuplot_quote(channels[c].name),
                          c + 1);
      curves +=
          fmt::format("{}{} using ({}):{} notitle", c ? ", " : "",
                      orchestration::gnuplot_quote((dir / "repeats.dat").string()), c + 1, c + 1);
    }
    const std::vector<orchestration::gnuplot_plot> plots{
        {"repeats.png", "a_w of every channel over the repeats",
         fmt::format("set title {}\nset style fill solid 0.3 border -1\nset style data boxplot\n"
                     "set boxwidth 0.5\nset xtics ({}) rotate by 30 right\nset xrange [0.3:{}]\n"
                     "set ylabel 'a_w (m/s^2)'\nplot {}\n",
                     orchestration::gnuplot_quote(
                         fmt::format("Repeatability: ISO 2631-1 a_w over {} runs", a.files.size())),
                     tics, channels.size() + 0.7, curves)}};
    for (const auto& p : orchestration::render_plots(dir, plots))
      spdlog::info("plot {}", p.string());
  }

  std::ostringstream out;
  const auto verdict = [](double cv) { return cv < ev::study_cv_good ? "good" : "not converged"; };
  if (a.json) {
    const auto figure = [&](const std::vector<double>& v, const ev::repeat_spread& s) {
      return json{{"values", numbers(v)},    {"mean", num(s.mean)}, {"sd", num(s.sd)},
                  {"cv", num(s.cv)},         {"min", num(s.min)},   {"max", num(s.max)},
                  {"verdict", verdict(s.cv)}};
    };
    json by_channel = json::array();
    for (const auto& ch : channels)
      by_channel.push_back({{"channel", ch.name},
                            {"weighting", ev::to_string(ch.w)},
                            {"a_w", figure(ch.a_w, ch.a_w_spread)},
                            {"rms", figure(ch.rms, ch.rms_spread)}});
    out << json_line({{"files", a.files},
                      {"cv_good_below", num(ev::study_cv_good)},
                      {"channels", std::move(by_channel)}});
  } else {
    out << fmt::format(
        "{} repeats; CV = sample σ / mean of each run's figure (the study's eq. 4.2, good below "
        "{:g} %)\n",
        a.files.size(), 100 * ev::study_cv_good);
    out << fmt::format("{:<28} {:>4} {:>11} {:>8} {:>14}  {:>11} {:>8}\n", "channel", "W",
                       "mean a_w", "CV a_w", "", "mean r.m.s.", "CV r.m.s.");
    for (const auto& ch : channels)
      out << fmt::format("{:<28} {:>4} {:>11.4g} {:>7.2f}% {:>14}  {:>11.4g} {:>7.2f}%\n", ch.name,
                         ev::to_string(ch.w), ch.a_w_spread.mean, 100 * ch.a_w_spread.cv,
                         verdict(ch.a_w_spread.cv), ch.rms_spread.mean, 100 * ch.rms_spread.cv);
  }
  std::cout << out.str();
  std::cout.flush();
  if (!std::cout) throw std::runtime_error("standard output: write failed");
  return exit_ok;
}

const registration reg{
    "repeats", "convergence of repeated runs: CV of each channel's a_w and r.m.s., with a boxplot",
    [](CLI::App& sub) -> runner {
      auto args = std::make_shared<repeats_args>();
      sub.add_option("files", args->files,
                     "two or more CSVs of the same test (as `evaluate` reads)")
          ->required();
      sub.add_flag("--json", args->json, "print one JSON object instead of a table");
      sub.add_option("--plot", args->plot_dir, "folder for the boxplot (repeats.png, repeats.dat)");
      return [args] { return run_repeats(*args); };
    },
    "busride simulate --road random --seed 1 --seats row3 --duration-s 2 --out r1.csv && busride "
    "simulate --road random --seed 2 --seats row3 --duration-s 2 --out r2.csv && busride repeats "
    "r1.csv r2.csv"};

}  // namespace
}  // namespace busride::cli
