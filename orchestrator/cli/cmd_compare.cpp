// `busride compare REFERENCE.csv MODEL.csv`: model against measurement, pair by pair (issue 13,
// the source study's table of MAE, MSE, RMSE, MAPE). Both files are read as `evaluate` reads
// them (busride/evaluator/acceleration_csv.hpp), put on the lower of their two rates over their
// common time span, optionally aligned by cross-correlation, and compared.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <sstream>

#include "busride/common/error.hpp"
#include "busride/evaluator/acceleration_csv.hpp"
#include "busride/evaluator/comparison.hpp"
#include "busride/report/gnuplot.hpp"
#include "cli/command.hpp"
#include "cli/json_output.hpp"
#include "cli/pair_json.hpp"

namespace busride::cli {
namespace {

namespace ev = busride::evaluator;
using common::input_error;

struct compare_args {
  std::string reference, model;
  std::vector<std::string> maps;
  std::string align = "none";
  double max_lag_s = 2.0;
  bool json = false;
  std::string plot_dir;
};

std::string channel_names(const ev::acceleration_table& t) {
  std::string out;
  for (const auto& c : t.channels) out += (out.empty() ? "" : ", ") + c.name;
  return out.empty() ? "none" : out;
}

const ev::channel_column& channel(const ev::acceleration_table& t, const std::string& name,
                                  const std::string& option) {
  if (const auto* c = t.find(name)) return *c;
  throw input_error(option, "no acceleration channel '" + name + "' in " + t.path +
                                " (channels: " + channel_names(t) + ")");
}

ev::weighting weighting_of(const ev::channel_column& c) {
  return c.axis == 'x' || c.axis == 'y' ? ev::weighting::wd : ev::weighting::wk;
}

int run_compare(const compare_args& a) {
  const auto ref = ev::read_acceleration_csv(a.reference);
  const auto mod = ev::read_acceleration_csv(a.model);
  if (a.align != "none" && a.align != "xcorr")
    throw input_error("--align", "expected xcorr or none, got '" + a.align + "'");
  if (!(a.max_lag_s > 0)) throw input_error("--max-lag-s", "must be positive");
  std::vector<std::pair<const ev::channel_column*, const ev::channel_column*>> pairs;
  for (const auto& m : a.maps) {
    const auto eq = m.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == m.size())
      throw input_error("--map " + m, "expected REF_COL=MODEL_COL");
    pairs.emplace_back(&channel(ref, m.substr(0, eq), "--map " + m),
                       &channel(mod, m.substr(eq + 1), "--map " + m));
  }
  if (a.maps.empty())
    for (const auto& c : ref.channels)
      if (const auto* other = mod.find(c.name)) pairs.emplace_back(&c, other);
  if (pairs.empty())
    throw input_error(a.model,
                      "no channel of the same name in both files: pair them with --map "
                      "REF_COL=MODEL_COL (reference: " +
                          channel_names(ref) + "; model: " + channel_names(mod) + ")");
  std::vector<orchestration::gnuplot_plot> plots;
  if (!a.plot_dir.empty()) std::filesystem::create_directories(a.plot_dir);
  ev::compare_options o;
  o.align = a.align == "xcorr";
  o.max_lag_s = a.max_lag_s;
  std::ostringstream out;
  json json_pairs = json::array();
  if (!a.json)
    out << fmt::format(
        "{:<22} {:<22} {:>8} {:>9} {:>9} {:>9} {:>8} {:>9} {:>7} {:>7} {:>9} {:>9}\n", "reference",
        "model", "offset s", "MAE", "RMSE", "MAPE %", "study %", "MSE", "r", "R2", "a_w ref",
        "a_w mod");
  std::vector<std::string> table_notes;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto& [r, m] = pairs[i];
    o.w = weighting_of(*r);
    ev::pair_comparison c;
    try {
      c = ev::compare_signals({r->samples, ref.fs_hz, ref.t0_s}, {m->samples, mod.fs_hz, mod.t0_s},
                              o);
    } catch (const std::invalid_argument& e) {
      throw input_error(a.reference + " '" + r->name + "' / " + a.model + " '" + m->name + "'",
                        e.what());
    }
    if (!a.plot_dir.empty()) {
      // The pair as compared: on the common rate, the model shifted by the offset found.
      const auto aligned =
          ev::aligned_pair({r->samples, ref.fs_hz, ref.t0_s}, {m->samples, mod.fs_hz, mod.t0_s}, c);
      const std::vector<std::span<const double>> signals{aligned.first, aligned.second};
      for (auto& p : orchestration::overlay_plots(
               a.plot_dir, fmt::format("pair{}", i + 1), r->name + " vs " + m->name,
               {"reference " + r->name, "model " + m->name}, signals, c.rate_hz, c.start_s,
               "acceleration (m/s^2)"))
        plots.push_back(std::move(p));
    }
    const auto& e = c.errors;
    // Figures that are undefined for this pair, and why (null in JSON, n/a in the table).
    std::vector<std::string> notes;
    if (!std::isfinite(e.mape_percent))
      notes.push_back(
          "mape is undefined: no reference sample is above 5 % of the reference's peak");
    if (!std::isfinite(c.mape_study_percent))
      notes.push_back("mape_study is undefined: the model is zero at every sample");
    if (!std::isfinite(e.correlation) || !std::isfinite(c.r2))
      notes.push_back("r and r2 are undefined: a constant signal has no correlation");
    for (const double v : {c.offset_s, e.mae, e.mse, e.rmse, c.reference_a_w, c.model_a_w,
                           c.reference_vdv, c.model_vdv})
      if (!std::isfinite(v)) {
        notes.push_back("a figure is not a finite number");
        break;
      }
    for (const auto& note : notes) spdlog::warn("{} / {}: {}", r->name, m->name, note);
    if (a.json) {
      json_pairs.push_back(pair_json(r->name, m->name, c, notes));
    } else {
      const char* g = "{:.4g}";
      out << fmt::format(
          "{:<22} {:<22} {:>8} {:>9} {:>9} {:>9} {:>8} {:>9} {:>7} {:>7} {:>9} {:>9}\n", r->name,
          m->name, cell(c.offset_s, g), cell(e.mae, g), cell(e.rmse, g), cell(e.mape_percent, g),
          cell(c.mape_study_percent, g), cell(e.mse, g), cell(e.correlation, "{:.4f}"),
          cell(c.r2, "{:.4f}"), cell(c.reference_a_w, g), cell(c.model_a_w, g));
      for (const auto& note : notes) table_notes.push_back(r->name + " / " + m->name + ": " + note);
    }
  }
  if (!a.plot_dir.empty()) {
    for (const auto& p : orchestration::render_plots(a.plot_dir, plots))
      spdlog::info("plot {}", p.string());
  }
  if (a.json)
    out << json_line({{"reference_file", a.reference},
                      {"model_file", a.model},
                      {"align", a.align},
                      {"pairs", std::move(json_pairs)}});
  else {
    out << "MAPE %: denominator the reference, samples above 5 % of its peak; study %: the source "
           "study's eq. 4.9 (denominator the model). a_w: Wk for z, Wd for x/y (m/s^2).\n";
    for (const auto& note : table_notes) out << "n/a: " << note << "\n";
  }
  std::cout << out.str();
  std::cout.flush();
  if (!std::cout) throw std::runtime_error("standard output: write failed");
  return exit_ok;
}

const registration reg{
    "compare", "model against measurement: MAE, MSE, RMSE, MAPE, r, R2, a_w and VDV per pair",
    [](CLI::App& sub) -> runner {
      auto args = std::make_shared<compare_args>();
      sub.add_option("reference", args->reference, "measured CSV (as `evaluate` reads it)")
          ->required();
      sub.add_option("model", args->model, "simulated CSV")->required();
      sub.add_option("--map", args->maps,
                     "REF_COL=MODEL_COL (repeatable); default: the channels named alike in both");
      sub.add_option("--align", args->align,
                     "xcorr: shift the model by the delay of the best cross-correlation; none")
          ->capture_default_str();
      sub.add_option("--max-lag-s", args->max_lag_s, "search range of --align xcorr")
          ->capture_default_str();
      sub.add_flag("--json", args->json, "print one JSON object instead of a table");
      sub.add_option("--plot", args->plot_dir,
                     "folder for PNG overlays of each pair's time histories and PSDs (gnuplot)");
      return [args] { return run_compare(*args); };
    },
    "busride simulate --seats row3 --duration-s 2 --out a.csv && busride simulate --seats row3 "
    "--duration-s 2 --speed-kmh 25 --out b.csv && busride compare a.csv b.csv"};

}  // namespace
}  // namespace busride::cli
