// busride calibrate MEASURED.csv --map REF=MODEL ... --vary PATH=LO:HI ... (issue 28): fits
// model parameters to a measurement by minimising the loss of `compare`'s pairs (aligned as
// compare aligns them), with approximate 95 % intervals from the Jacobian at the optimum:
// cov = (JᵀJ)⁻¹ · s², s² = Σ residual² / (N − p).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlopt.hpp>

#include "busride/chain/chain.hpp"
#include "busride/common/error.hpp"
#include "busride/distributed/pool.hpp"
#include "busride/evaluator/acceleration_csv.hpp"
#include "busride/evaluator/comparison.hpp"
#include "busride/farm/results.hpp"
#include "busride/farm/sweep.hpp"
#include "busride/optim/parameters.hpp"
#include "busride/report/gnuplot.hpp"
#include "cli/command.hpp"
#include "cli/json_output.hpp"
#include "cli/pair_json.hpp"
#include "cli/scenario_options.hpp"

namespace busride::cli {
namespace {

namespace fs = std::filesystem;
namespace ev = busride::evaluator;
namespace orch = busride::orchestration;
using common::input_error;

struct calibrate_args {
  std::string measured;
  std::vector<std::string> maps, vary;
  scenario_cli_options scenario;
  std::string loss = "rmse";
  std::string align = "none";
  double max_lag_s = 2.0;
  int max_evals = 200;
  std::string floor_csv, floor_seat;
  std::string out;
  bool json = false;
};

ev::weighting weighting_of(const ev::channel_column& c) {
  return c.axis == 'x' || c.axis == 'y' ? ev::weighting::wd : ev::weighting::wk;
}

const ev::channel_column& channel(const ev::acceleration_table& t, const std::string& name,
                                  const std::string& option) {
  if (const auto* c = t.find(name)) return *c;
  std::string names;
  for (const auto& c : t.channels) names += (names.empty() ? "" : ", ") + c.name;
  throw input_error(
      option, "no acceleration channel '" + name + "' in " + t.path + " (channels: " + names + ")");
}

struct fit_state {
  const calibrate_args& a;
  const orch::design_space& space;
  const ev::acceleration_table& ref;
  std::vector<std::pair<std::string, std::string>> pairs;  // reference, model column
  fs::path work;
  int evaluations = 0;

  std::unique_ptr<orch::scenario_executor> replay;  // --floor-from-csv: `busride run` over DDS

  ev::acceleration_table simulate(const std::vector<double>& x) {
    ++evaluations;
    auto st = space.materialise(x, work / "configs");
    if (!replay) {
      orch::csv_sink sink(work / "model.csv");
      orch::run_in_process(st.scenarios.at(0).spec, sink);
      return ev::read_acceleration_csv((work / "model.csv").string());
    }
    // The recorded floor replayed at one seat: only the distributed run has the sensor reader.
    st.scenarios.at(0).keep_timeseries = true;
    const fs::path dir = work / "run";
    fs::remove_all(dir);
    orch::sweep_options so;
    so.out = dir;
    so.report = false;
    so.retries = 1;
    const auto r = orch::run_sweep(st, *replay, so);
    if (r.failed)
      throw std::runtime_error("busride run with --floor-from-csv failed: " +
                               (r.failures.empty() ? std::string("?") : r.failures[0]));
    return ev::read_acceleration_csv(
        (orch::results_layout{dir}.scenario(st.scenarios[0].spec.id) / "timeseries.csv").string());
  }
  ev::compare_options options(const ev::channel_column& r) const {
    ev::compare_options o;
    o.align = a.align == "xcorr";
    o.max_lag_s = a.max_lag_s;
    o.w = weighting_of(r);
    return o;
  }
  std::vector<ev::pair_comparison> compare(const ev::acceleration_table& mod) const {
    std::vector<ev::pair_comparison> out;
    for (const auto& [rn, mn] : pairs) {
      const auto& r = channel(ref, rn, "--map " + rn + "=" + mn);
      const auto& m = channel(mod, mn, "--map " + rn + "=" + mn);
      try {
        out.push_back(ev::compare_signals({r.samples, ref.fs_hz, ref.t0_s},
                                          {m.samples, mod.fs_hz, mod.t0_s}, options(r)));
      } catch (const std::invalid_argument& e) {
        throw input_error(a.measured + " '" + rn + "' / model '" + mn + "'", e.what());
      }
    }
    return out;
  }
  double loss_of(const std::vector<ev::pair_comparison>& cs) const {
    double sum = 0;
    for (const auto& c : cs) sum += a.loss == "mae" ? c.errors.mae : c.errors.rmse;
    return sum / static_cast<double>(cs.size());
  }
  // model − reference of every pair, aligned as `cs` (the optimum's) aligned them.
  Eigen::VectorXd residuals(const ev::acceleration_table& mod,
                            const std::vector<ev::pair_comparison>& cs,
                            std::vector<std::size_t>* lengths) const {
    std::vector<double> all;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const auto& r = channel(ref, pairs[i].first, "--map");
      const auto& m = channel(mod, pairs[i].second, "--map");
      const auto [rs, ms] = ev::aligned_pair({r.samples, ref.fs_hz, ref.t0_s},
                                             {m.samples, mod.fs_hz, mod.t0_s}, cs[i]);
      std::size_t n = std::min(rs.size(), ms.size());
      if (lengths) {
        if (lengths->size() <= i) lengths->push_back(n);
        n = std::min(n, (*lengths)[i]);
        (*lengths)[i] = n;
      }
      for (std::size_t j = 0; j < n; ++j) all.push_back(ms[j] - rs[j]);
    }
    return Eigen::Map<Eigen::VectorXd>(all.data(), static_cast<Eigen::Index>(all.size()));
  }
};

int run_calibrate(const calibrate_args& a) {
  if (a.loss != "rmse" && a.loss != "mae")
    throw input_error("--loss", "expected rmse or mae, got '" + a.loss + "'");
  if (a.align != "none" && a.align != "xcorr")
    throw input_error("--align", "expected xcorr or none, got '" + a.align + "'");
  const auto ref = ev::read_acceleration_csv(a.measured);
  orch::study st;
  st.name = "calibrate";
  st.source = "command line";
  orch::study_scenario one;
  one.spec = scenario_from_cli(a.scenario);
  one.sweep = "scenarios";
  st.scenarios.push_back(one);
  std::vector<orch::design_parameter> params;
  for (const auto& v : a.vary) params.push_back(orch::parse_design_parameter(v, "--vary " + v));
  const orch::design_space space(st, params);
  const std::size_t n = space.size();

  fit_state f{a, space, ref, {}, fs::path(a.out) / "work", 0, nullptr};
  for (const auto& m : a.maps) {
    const auto eq = m.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == m.size())
      throw input_error("--map " + m, "expected REF_COL=MODEL_COL");
    (void)channel(ref, m.substr(0, eq), "--map " + m);
    f.pairs.emplace_back(m.substr(0, eq), m.substr(eq + 1));
  }
  if (f.pairs.empty())
    throw input_error("--map", "pair at least one column: --map REF_COL=MODEL_COL");
  fs::create_directories(f.work);
  if (a.floor_csv.empty() != a.floor_seat.empty())
    throw input_error("--floor-from-csv/--floor-seat", "give both or neither");
  if (!a.floor_csv.empty()) {
    if (!fs::exists(a.floor_csv))
      throw input_error("--floor-from-csv", "no such file " + a.floor_csv);
    orch::dds_executor_options d;
    d.busride = fs::canonical("/proc/self/exe");
    d.extra_arguments = {"--floor-from-csv", fs::absolute(a.floor_csv).string(), "--floor-seat",
                         a.floor_seat};
    // Every evaluation replays on one warm set of component processes.
    f.replay = orch::make_pool_executor(d);
  }

  const auto to_x = [&](const std::vector<double>& u) {
    std::vector<double> x(n);
    for (std::size_t k = 0; k < n; ++k) {
      const auto& p = space.parameters()[k];
      x[k] = p.lo + std::clamp(u[k], 0.0, 1.0) * (p.hi - p.lo);
    }
    return x;
  };
  std::vector<double> u(n), start(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& p = space.parameters()[k];
    u[k] = std::clamp((space.start()[k] - p.lo) / (p.hi - p.lo), 0.0, 1.0);
  }
  start = to_x(u);
  const auto start_cmp = f.compare(f.simulate(start));
  const double loss_start = f.loss_of(start_cmp);

  struct data {
    fit_state* f;
    std::function<std::vector<double>(const std::vector<double>&)> to_x;
    std::exception_ptr error;
  } d{&f, to_x, nullptr};
  nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(n));
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_maxeval(a.max_evals);
  opt.set_xtol_rel(1e-6);
  opt.set_initial_step(std::vector<double>(n, 0.1));
  opt.set_min_objective(
      [](unsigned m, const double* uu, double*, void* p) -> double {
        auto* dd = static_cast<data*>(p);
        try {
          return dd->f->loss_of(dd->f->compare(dd->f->simulate(dd->to_x({uu, uu + m}))));
        } catch (...) {
          dd->error = std::current_exception();
          throw nlopt::forced_stop();
        }
      },
      &d);
  double loss = loss_start;
  std::string stop;
  try {
    opt.optimize(u, loss);
  } catch (const nlopt::forced_stop&) {
    if (d.error) std::rethrow_exception(d.error);
  } catch (const nlopt::roundoff_limited&) {
  }
  const auto x = to_x(u);
  const auto best_model = f.simulate(x);
  const auto best_cmp = f.compare(best_model);
  loss = f.loss_of(best_cmp);

  // The Jacobian of the residuals at the optimum, by central differences, alignment held.
  std::vector<std::size_t> lengths;
  Eigen::VectorXd r0 = f.residuals(best_model, best_cmp, &lengths);
  std::vector<Eigen::VectorXd> columns;
  std::vector<double> steps(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& p = space.parameters()[k];
    steps[k] = std::max(1e-4 * std::abs(x[k]), 1e-6 * (p.hi - p.lo));
    auto xp = x, xm = x;
    xp[k] += steps[k];
    xm[k] -= steps[k];
    const auto rp = f.residuals(f.simulate(xp), best_cmp, &lengths);
    const auto rm = f.residuals(f.simulate(xm), best_cmp, &lengths);
    columns.push_back(
        (rp.head(std::min(rp.size(), rm.size())) - rm.head(std::min(rp.size(), rm.size()))) /
        (2 * steps[k]));
  }
  Eigen::Index rows = r0.size();
  for (const auto& c : columns) rows = std::min(rows, c.size());
  Eigen::MatrixXd jac(rows, static_cast<Eigen::Index>(n));
  for (std::size_t k = 0; k < n; ++k) jac.col(static_cast<Eigen::Index>(k)) = columns[k].head(rows);
  const double dof = static_cast<double>(rows) - static_cast<double>(n);
  const double s2 = dof > 0 ? r0.head(rows).squaredNorm() / dof : std::nan("");
  const Eigen::MatrixXd jtj = jac.transpose() * jac;
  Eigen::MatrixXd cov = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(n),
                                                  static_cast<Eigen::Index>(n), std::nan(""));
  Eigen::FullPivLU<Eigen::MatrixXd> lu(jtj);
  if (lu.isInvertible())
    cov = lu.inverse() * s2;
  else
    spdlog::warn("JᵀJ is singular at the optimum: a parameter does not change the pairs");

  constexpr double z95 = 1.959963984540054;
  json parameters = json::array();
  std::vector<double> ci_low(n), ci_high(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double half =
        z95 * std::sqrt(cov(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k)));
    ci_low[k] = x[k] - half;
    ci_high[k] = x[k] + half;
    parameters.push_back({{"path", space.parameters()[k].path.text},
                          {"value", num(x[k])},
                          {"ci_low", num(x[k] - half)},
                          {"ci_high", num(x[k] + half)},
                          {"start", num(start[k])}});
  }
  json pairs = json::array();
  for (std::size_t i = 0; i < f.pairs.size(); ++i)
    pairs.push_back(pair_json(f.pairs[i].first, f.pairs[i].second, best_cmp[i], {}));
  const json result{{"parameters", parameters},
                    {"loss", num(loss)},
                    {"loss_start", num(loss_start)},
                    {"evaluations", f.evaluations},
                    {"pairs", pairs}};

  const fs::path out(a.out);
  space.write_configs(x, out / "best");
  orch::write_file_atomically(out / "calibration.json", result.dump(2) + "\n");
  // The report: r and R² before and after, and the pairs overlaid at the optimum.
  std::string table, images;
  for (std::size_t i = 0; i < f.pairs.size(); ++i)
    table += fmt::format(
        "<tr><td>{} / {}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.4f}</td></tr>\n",
        f.pairs[i].first, f.pairs[i].second, start_cmp[i].errors.correlation, start_cmp[i].r2,
        best_cmp[i].errors.correlation, best_cmp[i].r2);
  try {
    std::vector<orch::gnuplot_plot> plots;
    fs::create_directories(out / "plots");
    const auto start_model = f.simulate(start);
    for (std::size_t i = 0; i < f.pairs.size(); ++i) {
      const auto& r = channel(ref, f.pairs[i].first, "--map");
      const auto& m = channel(best_model, f.pairs[i].second, "--map");
      const auto& m0 = channel(start_model, f.pairs[i].second, "--map");
      const auto al = ev::aligned_pair({r.samples, ref.fs_hz, ref.t0_s},
                                       {m.samples, best_model.fs_hz, best_model.t0_s}, best_cmp[i]);
      const auto al0 =
          ev::aligned_pair({r.samples, ref.fs_hz, ref.t0_s},
                           {m0.samples, start_model.fs_hz, start_model.t0_s}, best_cmp[i]);
      const std::size_t len = std::min({al.first.size(), al.second.size(), al0.second.size()});
      const std::vector<std::span<const double>> signals{std::span(al.first).first(len),
                                                         std::span(al0.second).first(len),
                                                         std::span(al.second).first(len)};
      for (auto& p :
           orch::overlay_plots(out / "plots", fmt::format("pair{}", i + 1),
                               f.pairs[i].first + " vs " + f.pairs[i].second,
                               {"measured", "model at the start", "model fitted"}, signals,
                               best_cmp[i].rate_hz, best_cmp[i].start_s, "acceleration (m/s^2)"))
        plots.push_back(std::move(p));
    }
    fs::create_directories(out / "plots");
    orch::render_plots(out / "plots", plots);
    for (const auto& p : plots)
      images += fmt::format(
          "<figure><img src=\"plots/{}\" width=\"720\"><figcaption>{}"
          "</figcaption></figure>\n",
          p.file, p.caption);
  } catch (const std::exception& e) {
    images = fmt::format("<p>plots unavailable: {}</p>\n", e.what());
  }
  std::string prow;
  for (std::size_t k = 0; k < n; ++k)
    prow +=
        fmt::format("<tr><td>{}</td><td>{:.6g}</td><td>{:.6g}</td><td>{:.6g} .. {:.6g}</td></tr>\n",
                    space.parameters()[k].path.text, start[k], x[k], ci_low[k], ci_high[k]);
  orch::write_file_atomically(
      out / "report.html",
      fmt::format("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>busride calibrate"
                  "</title></head><body>\n<h1>Calibration against {}</h1>\n<p>loss ({}) {:.6g} "
                  "at the start, {:.6g} fitted, {} evaluations</p>\n<table><tr><th>parameter</th>"
                  "<th>start</th><th>fitted</th><th>95 % interval</th></tr>\n{}</table>\n<table>"
                  "<tr><th>pair</th><th>r start</th><th>R² start</th><th>r fitted</th><th>R² "
                  "fitted</th></tr>\n{}</table>\n{}</body></html>\n",
                  a.measured, a.loss, loss_start, loss, f.evaluations, prow, table, images));
  fs::remove_all(f.work);

  if (a.json) {
    std::cout << json_line(result);
  } else {
    std::cout << fmt::format("loss ({}) {:.6g} -> {:.6g} in {} evaluations\n", a.loss, loss_start,
                             loss, f.evaluations);
    for (std::size_t k = 0; k < n; ++k)
      std::cout << fmt::format("  {} = {:.6g}  95 % [{}, {}]  (start {:.6g})\n",
                               space.parameters()[k].path.text, x[k], cell(ci_low[k], "{:.6g}"),
                               cell(ci_high[k], "{:.6g}"), start[k]);
    for (std::size_t i = 0; i < f.pairs.size(); ++i)
      std::cout << fmt::format("  {} / {}: r {:.4f} -> {:.4f}, R2 {:.4f} -> {:.4f}\n",
                               f.pairs[i].first, f.pairs[i].second, start_cmp[i].errors.correlation,
                               best_cmp[i].errors.correlation, start_cmp[i].r2, best_cmp[i].r2);
    std::cout << "report: " << (out / "report.html").string() << "\n";
  }
  return exit_ok;
}

const registration reg{
    "calibrate", "fit model parameters to a measurement (compare's pairs, 95 % intervals)",
    [](CLI::App& sub) -> runner {
      auto a = std::make_shared<calibrate_args>();
      sub.add_option("measured", a->measured, "measured CSV (as `compare` reads it)")->required();
      sub.add_option("--map", a->maps, "REF_COL=MODEL_COL (repeatable): the pairs fitted")
          ->required();
      sub.add_option(
             "--vary", a->vary,
             "PATH=LO:HI (repeatable), e.g. occupant.links[seat].stiffness_n_per_m=3000:12000;"
             " the start is the config's value")
          ->required();
      add_scenario_options(sub, a->scenario);
      sub.add_option("--loss", a->loss, "rmse | mae (mean over the pairs)")->capture_default_str();
      sub.add_option("--align", a->align, "xcorr | none, as `compare --align`")
          ->capture_default_str();
      sub.add_option("--max-lag-s", a->max_lag_s, "search range of --align xcorr")
          ->capture_default_str();
      sub.add_option("--max-evals", a->max_evals, "evaluations of the fit at most")
          ->check(CLI::Range(1, 100000))
          ->capture_default_str();
      sub.add_option("--floor-from-csv", a->floor_csv,
                     "replay this recorded floor acceleration at --floor-seat instead of the "
                     "vehicle (each evaluation a `busride run` over loopback DDS)");
      sub.add_option("--floor-seat", a->floor_seat, "seat whose floor comes from --floor-from-csv");
      sub.add_option("--out", a->out, "output folder: calibration.json, best/, report.html")
          ->required();
      sub.add_flag("--json", a->json, "print one JSON object");
      return [a] { return run_calibrate(*a); };
    },
    "busride simulate --seats row3 --duration-s 2 --out m.csv && busride calibrate m.csv --map "
    "row3.seat.acc_z=row3.seat.acc_z --vary 'occupant.links[seat].damping_n_s_per_m=500:1500' "
    "--seats row3 --duration-s 2 --out fit"};

}  // namespace
}  // namespace busride::cli
