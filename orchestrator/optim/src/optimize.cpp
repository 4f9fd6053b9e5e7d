#include "busride/optim/optimize.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>
#include <sstream>

#include "busride/common/error.hpp"
#include "busride/report/gnuplot.hpp"
#include "busride/vehicle/vehicle_model.hpp"

namespace busride::orchestration {
namespace {

namespace fs = std::filesystem;
using common::input_error;
using clock_type = std::chrono::steady_clock;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

struct algorithm_entry {
  const char* name;
  nlopt::algorithm id;
  bool constraints;  // holds inequality constraints itself (else wrapped in AUGLAG)
};

const std::vector<algorithm_entry>& algorithms() {
  static const std::vector<algorithm_entry> a{
      {"bobyqa", nlopt::LN_BOBYQA, false},         {"cobyla", nlopt::LN_COBYLA, true},
      {"neldermead", nlopt::LN_NELDERMEAD, false}, {"direct", nlopt::GN_DIRECT_L, false},
      {"crs2", nlopt::GN_CRS2_LM, false},          {"isres", nlopt::GN_ISRES, true}};
  return a;
}

std::string stop_reason(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return "success";
    case nlopt::STOPVAL_REACHED:
      return "stopval reached";
    case nlopt::FTOL_REACHED:
      return "ftol reached";
    case nlopt::XTOL_REACHED:
      return "xtol reached";
    case nlopt::MAXEVAL_REACHED:
      return "max evaluations reached";
    case nlopt::MAXTIME_REACHED:
      return "max time reached";
    case nlopt::FORCED_STOP:
      return "forced stop";
    default:
      return fmt::format("nlopt result {}", static_cast<int>(r));
  }
}

std::string csv_quote(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

std::string header(const design_space& space, const std::vector<constraint>& cons) {
  std::string h = "index";
  for (const auto& p : space.parameters()) h += "," + csv_quote(p.path.text);
  h += ",objective";
  for (const auto& c : cons) h += "," + csv_quote(c.text);
  return h + ",status";
}

std::string row(const evaluation& e) {
  std::string r = std::to_string(e.index);
  for (const double v : e.x) r += fmt::format(",{:.17g}", v);
  r += fmt::format(",{:.17g}", e.objective);
  for (const double v : e.constraints) r += fmt::format(",{:.17g}", v);
  return r + "," + csv_quote(e.status);
}

// Rows of an earlier run of the same optimisation; throws when the file holds another one.
std::vector<evaluation> read_evaluations(const fs::path& path, const std::string& expected,
                                         std::size_t parameters, std::size_t constraints) {
  std::vector<evaluation> out;
  std::ifstream in(path);
  if (!in) return out;
  std::string line;
  if (!std::getline(in, line)) return out;
  if (line != expected)
    throw input_error(path.string(), "holds the evaluations of another optimisation (header '" +
                                         line + "', this one is '" + expected +
                                         "'): give another --out or remove the folder");
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::size_t at = 0;
    const std::size_t numeric = 1 + parameters + 1 + constraints;
    for (std::size_t k = 0; k < numeric; ++k) {
      const auto comma = line.find(',', at);
      if (comma == std::string::npos) break;
      cells.push_back(line.substr(at, comma - at));
      at = comma + 1;
    }
    if (cells.size() != numeric) {
      // A row cut short by an interrupted write: that evaluation runs again.
      continue;
    }
    std::string status = line.substr(at);
    if (status.size() >= 2 && status.front() == '"') {
      status = status.substr(1, status.size() - 2);
      for (std::size_t q = status.find("\"\""); q != std::string::npos;
           q = status.find("\"\"", q + 1))
        status.erase(q, 1);
    }
    evaluation e;
    try {
      e.index = std::stoi(cells[0]);
      for (std::size_t k = 0; k < parameters; ++k) e.x.push_back(std::stod(cells[1 + k]));
      e.objective = std::stod(cells[1 + parameters]);
      for (std::size_t k = 0; k < constraints; ++k)
        e.constraints.push_back(std::stod(cells[2 + parameters + k]));
    } catch (const std::exception&) {
      throw input_error(fmt::format("{}:{}", path.string(), number), "malformed evaluation row");
    }
    e.status = status;
    e.reused = true;
    out.push_back(std::move(e));
  }
  return out;
}

double max_body_hz(const config::Vehicle& v, const std::string& where) {
  const auto model = vehicle::vehicle_model::from_config(v, where);
  double best = 0;
  for (const auto& c : model.sprung_frequency_checks()) best = std::max(best, c.frequency_hz);
  return best;
}

// The cells of one evaluation's study: no time series (the optimiser reads metrics only).
study without_timeseries(study st) {
  for (auto& c : st.scenarios) c.keep_timeseries = false;
  return st;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

void write_report(const fs::path& dir, const design_space& space, const optimize_options& o,
                  const optimize_outcome& r) {
  const fs::path plots = dir / "plots";
  fs::create_directories(plots);
  // Convergence: every evaluation's objective and the best feasible one so far.
  std::string conv;
  double best = nan;
  for (const auto& e : r.evaluations) {
    if (e.feasible() && (std::isnan(best) || e.objective < best)) best = e.objective;
    conv +=
        fmt::format("{} {:.10g} {:.10g}\n", e.index, e.status == "ok" ? e.objective : nan, best);
  }
  write_text_file(plots / "convergence.dat", conv);
  std::vector<gnuplot_plot> list;
  list.push_back({"convergence.png", "objective of every evaluation and the best feasible so far",
                  "set title 'convergence'\nset xlabel 'evaluation'\nset ylabel " +
                      gnuplot_quote(o.objective) + "\nset datafile missing 'nan'\nplot " +
                      gnuplot_quote((plots / "convergence.dat").string()) +
                      " u 1:2 w p pt 7 "
                      "t 'evaluation', '' u 1:3 w l lw 2 t 'best feasible'\n"});
  for (std::size_t k = 0; k < space.size(); ++k) {
    std::string dat;
    for (const auto& e : r.evaluations) dat += fmt::format("{} {:.10g}\n", e.index, e.x[k]);
    const auto name = fmt::format("parameter{}", k + 1);
    write_text_file(plots / (name + ".dat"), dat);
    const auto& p = space.parameters()[k];
    list.push_back({name + ".png", p.path.text,
                    "set title " + gnuplot_quote(p.path.text) +
                        "\nset xlabel 'evaluation'\nset ylabel 'value'\n" +
                        fmt::format("set yrange [{:g}:{:g}]\n", p.lo, p.hi) + "plot " +
                        gnuplot_quote((plots / (name + ".dat")).string()) +
                        " u 1:2 w lp pt 7 t ''\n"});
  }
  std::string images;
  try {
    render_plots(plots, list);
    for (const auto& p : list)
      images += fmt::format(
          "<figure><img src=\"plots/{}\" width=\"720\"><figcaption>{}"
          "</figcaption></figure>\n",
          p.file, html_escape(p.caption));
  } catch (const std::exception& e) {
    images = "<p>plots unavailable: " + html_escape(e.what()) + "</p>\n";
  }
  // Comfort before (the start point) and after (the best point), a_w of every seat and point.
  std::map<std::string, std::pair<double, double>> table;
  std::vector<std::string> order;
  const auto fill = [&](const config::Results& res, bool after) {
    for (const auto& s : res.results())
      for (const auto& c : s.comfort()) {
        const auto key = s.id() + " " + c.seat() + " " + c.point();
        if (!table.count(key)) {
          order.push_back(key);
          table[key] = {nan, nan};
        }
        (after ? table[key].second : table[key].first) = c.a_w();
      }
  };
  fill(r.start_results, false);
  fill(r.best_results, true);
  std::string rows;
  for (const auto& k : order)
    rows += fmt::format("<tr><td>{}</td><td>{:.4f}</td><td>{:.4f}</td></tr>\n", html_escape(k),
                        table[k].first, table[k].second);
  std::string params;
  if (r.best >= 0)
    for (std::size_t k = 0; k < space.size(); ++k)
      params += fmt::format("<tr><td>{}</td><td>{:.6g}</td><td>{:.6g}</td></tr>\n",
                            html_escape(space.parameters()[k].path.text),
                            r.evaluations.front().x[k], r.evaluations[r.best].x[k]);
  const std::string html = fmt::format(
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>busride optimize</title>"
      "<style>body{{font-family:sans-serif}}td,th{{padding:2px 8px;text-align:right}}</style>"
      "</head><body>\n<h1>Optimisation</h1>\n<p>objective: <code>{}</code>; algorithm {}; {} "
      "evaluations ({} failed); stop: {}</p>\n<h2>Parameters</h2>\n<table><tr><th>path</th>"
      "<th>start</th><th>best</th></tr>\n{}</table>\n<h2>Convergence and parameter "
      "trajectories</h2>\n{}<h2>Comfort before and after (a_w, m/s²)</h2>\n<table><tr><th>"
      "scenario seat point</th><th>start</th><th>best</th></tr>\n{}</table>\n</body></html>\n",
      html_escape(o.objective), o.algorithm, r.evaluations.size(), r.failed, r.stop_reason, params,
      images, rows);
  write_file_atomically(dir / "report.html", html);
}

}  // namespace

const std::vector<std::string>& algorithm_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& a : algorithms()) n.push_back(a.name);
    return n;
  }();
  return names;
}

bool evaluation::feasible() const {
  return status == "ok" &&
         std::all_of(constraints.begin(), constraints.end(), [](double g) { return g <= 1e-9; });
}

optimize_outcome run_optimize(const study& st, const design_space& space,
                              scenario_executor& executor, const optimize_options& o) {
  const auto start = clock_type::now();
  const auto algo = std::find_if(algorithms().begin(), algorithms().end(),
                                 [&](const auto& a) { return o.algorithm == a.name; });
  if (algo == algorithms().end()) {
    std::string names;
    for (const auto& n : algorithm_names()) names += (names.empty() ? "" : ", ") + n;
    throw input_error("--algorithm",
                      "unknown algorithm '" + o.algorithm + "' (known: " + names + ")");
  }
  if (o.objective.empty()) throw input_error("--objective", "no objective given");
  if (o.max_evals < 1) throw input_error("--max-evals", "must be at least 1");
  const expression objective(o.objective, "--objective");
  std::vector<constraint> cons;
  for (const auto& c : o.constraints) cons.push_back(parse_constraint(c, "--constraint " + c));

  fs::create_directories(o.out / "evaluations");
  const auto csv_path = o.out / "evaluations.csv";
  const auto head = header(space, cons);
  std::map<std::vector<double>, evaluation> earlier;
  for (auto& e : read_evaluations(csv_path, head, space.size(), cons.size()))
    earlier.emplace(e.x, std::move(e));
  {
    // Rewritten from the rows this run reuses on, so a cut-short row never stays behind.
    std::ofstream csv(csv_path, std::ios::trunc);
    csv << head << "\n";
  }
  std::ofstream csv(csv_path, std::ios::app);

  optimize_outcome out;
  const std::size_t n = space.size();
  const auto to_x = [&](const double* u) {
    std::vector<double> x(n);
    for (std::size_t k = 0; k < n; ++k) {
      const auto& p = space.parameters()[k];
      x[k] = p.lo + std::clamp(u[k], 0.0, 1.0) * (p.hi - p.lo);
    }
    return x;
  };
  std::exception_ptr error;
  double worst = nan;
  const study base = without_timeseries(st);

  const auto results_of = [&](const std::vector<double>& x, const fs::path& dir) {
    const auto changed = space.materialise(x, dir / "configs");
    return collect_results(changed, results_layout{dir});
  };

  // One evaluation: reused from an earlier run, or a sweep of the study at x.
  const auto evaluate = [&](const std::vector<double>& x) -> const evaluation& {
    evaluation e;
    e.index = static_cast<int>(out.evaluations.size());
    if (auto it = earlier.find(x); it != earlier.end()) {
      e = it->second;
      e.index = static_cast<int>(out.evaluations.size());
      ++out.reused;
    } else {
      e.x = x;
      const fs::path dir = o.out / "evaluations" / fmt::format("{:04}", e.index);
      const auto t0 = clock_type::now();
      config::Results results;
      try {
        const auto changed = without_timeseries(space.materialise(x, dir / "configs"));
        sweep_options so;
        so.out = dir;
        so.workers = o.workers;
        so.report = false;
        so.stop = o.stop;
        so.retries = 0;
        const auto swept = run_sweep(changed, executor, so);
        if (swept.interrupted) throw nlopt::forced_stop();
        if (swept.failed) {
          e.status =
              "failed: " + (swept.failures.empty() ? "a scenario failed" : swept.failures[0]);
        } else {
          results = swept.results;
          e.status = "ok";
        }
      } catch (const nlopt::forced_stop&) {
        throw;
      } catch (const input_error&) {
        throw;
      } catch (const std::exception& ex) {
        e.status = std::string("failed: ") + ex.what();
      }
      if (e.status == "ok") {
        expression::context c{
            &results, [&] { return max_body_hz(space.vehicle_at(x), space.vehicle_source()); }};
        e.objective = objective.evaluate(c);
        for (const auto& g : cons) e.constraints.push_back(g.value(c));
        if (!std::isfinite(e.objective)) e.status = "failed: the objective is not a finite number";
      }
      if (e.status != "ok") {
        // The algorithm goes on with a penalty: worse than anything seen, every constraint
        // violated.
        e.objective = std::isnan(worst) ? 1e6 : worst + std::abs(worst) + 1.0;
        e.constraints.assign(cons.size(), 1e6);
        ++out.failed;
      }
      out.evaluation_s += std::chrono::duration<double>(clock_type::now() - t0).count();
    }
    if (e.status != "ok" && e.reused) ++out.failed;
    if (e.status == "ok") worst = std::isnan(worst) ? e.objective : std::max(worst, e.objective);
    csv << row(e) << "\n" << std::flush;
    out.evaluations.push_back(e);
    if (e.feasible() && (out.best < 0 || e.objective < out.evaluations[out.best].objective))
      out.best = e.index;
    if (o.on_progress) {
      optimize_progress p;
      p.done = static_cast<int>(out.evaluations.size());
      p.max_evals = o.max_evals;
      p.reused = out.reused;
      p.failed = out.failed;
      p.best = out.best >= 0 ? out.evaluations[out.best].objective : nan;
      p.elapsed_s = std::chrono::duration<double>(clock_type::now() - start).count();
      o.on_progress(p);
    }
    return out.evaluations.back();
  };

  // The normalised start: the study's values, clamped into the bounds.
  std::vector<double> u0(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& p = space.parameters()[k];
    u0[k] = std::clamp((space.start()[k] - p.lo) / (p.hi - p.lo), 0.0, 1.0);
  }

  const bool wrap = !cons.empty() && !algo->constraints;
  nlopt::opt opt(wrap ? nlopt::AUGLAG : algo->id, static_cast<unsigned>(n));
  nlopt::opt local(algo->id, static_cast<unsigned>(n));
  nlopt::srand(o.seed);
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_maxeval(o.max_evals);
  opt.set_xtol_rel(o.xtol_rel);
  if (wrap) {
    local.set_lower_bounds(std::vector<double>(n, 0.0));
    local.set_upper_bounds(std::vector<double>(n, 1.0));
    local.set_xtol_rel(o.xtol_rel);
    local.set_maxeval(o.max_evals);
    opt.set_local_optimizer(local);
  }
  opt.set_initial_step(std::vector<double>(n, 0.25));

  struct callback_data {
    std::function<double(const double*)> f;
  };
  // Evaluations at one x: the objective and then each constraint ask for the same point.
  std::vector<double> last_x;
  const evaluation* last = nullptr;
  const auto at = [&](const double* u) -> const evaluation& {
    const auto x = to_x(u);
    if (last && x == last_x) return *last;
    if (static_cast<int>(out.evaluations.size()) >= o.max_evals) throw nlopt::forced_stop();
    last = &evaluate(x);
    last_x = x;
    return *last;
  };
  out.evaluations.reserve(static_cast<std::size_t>(o.max_evals) + 1);
  callback_data fdata{[&](const double* u) { return at(u).objective; }};
  std::vector<callback_data> gdata;
  for (std::size_t k = 0; k < cons.size(); ++k)
    gdata.push_back({[&, k](const double* u) { return at(u).constraints[k]; }});
  struct guarded {
    callback_data* data;
    std::exception_ptr* error;
  };
  std::vector<guarded> guards;
  guards.reserve(cons.size() + 1);
  const auto guarded_call = [](unsigned, const double* u, double*, void* d) -> double {
    auto* gd = static_cast<guarded*>(d);
    try {
      return static_cast<callback_data*>(gd->data)->f(u);
    } catch (const nlopt::forced_stop&) {
      throw;
    } catch (...) {
      // NLopt would replace the message with its own: keep the exception and stop.
      *gd->error = std::current_exception();
      throw nlopt::forced_stop();
    }
  };
  guards.push_back({&fdata, &error});
  opt.set_min_objective(guarded_call, &guards.back());
  for (auto& g : gdata) {
    guards.push_back({&g, &error});
    opt.add_inequality_constraint(guarded_call, &guards.back(), 1e-6);
  }

  try {
    // The start first: the comfort "before" of the report, whatever the algorithm probes first.
    (void)at(u0.data());
    double f = 0;
    auto u = u0;
    const auto result = opt.optimize(u, f);
    out.stop_reason = stop_reason(result);
  } catch (const nlopt::forced_stop&) {
    if (error) std::rethrow_exception(error);
    if (o.stop && o.stop->load()) {
      out.interrupted = true;
      out.stop_reason = "interrupted";
    } else {
      out.stop_reason = "max evaluations reached";
    }
  } catch (const nlopt::roundoff_limited&) {
    out.stop_reason = "roundoff limited";
  } catch (const std::invalid_argument& e) {
    throw input_error("--algorithm " + o.algorithm, std::string("NLopt: ") + e.what());
  }
  if (error) std::rethrow_exception(error);
  if (out.stop_reason == "forced stop" && static_cast<int>(out.evaluations.size()) >= o.max_evals)
    out.stop_reason = "max evaluations reached";
  csv.close();

  const auto eval_dir = [&](int i) { return o.out / "evaluations" / fmt::format("{:04}", i); };
  if (!out.evaluations.empty() && out.evaluations.front().status == "ok")
    out.start_results = results_of(out.evaluations.front().x, eval_dir(0));
  if (out.best >= 0) {
    const auto& b = out.evaluations[out.best];
    // A best point reused from an earlier run lives in the folder of the index it had then
    // (the same index: a rerun asks for the same points in the same order).
    out.best_results = results_of(b.x, eval_dir(b.index));
    fs::remove_all(o.out / "best");
    space.write_configs(b.x, o.out / "best");
  }
  out.wall_s = std::chrono::duration<double>(clock_type::now() - start).count();

  nlohmann::ordered_json summary;
  nlohmann::ordered_json best = nullptr;
  if (out.best >= 0) {
    const auto& b = out.evaluations[out.best];
    best = nlohmann::ordered_json::object();
    nlohmann::ordered_json params = nlohmann::ordered_json::object();
    for (std::size_t k = 0; k < n; ++k) params[space.parameters()[k].path.text] = b.x[k];
    best["index"] = b.index;
    best["parameters"] = params;
    best["objective"] = b.objective;
    nlohmann::ordered_json cj = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < cons.size(); ++k)
      cj.push_back({{"constraint", cons[k].text},
                    {"value", cons[k].upper ? b.constraints[k] + cons[k].bound
                                            : cons[k].bound - b.constraints[k]},
                    {"holds", b.constraints[k] <= 1e-9}});
    best["constraints"] = cj;
  }
  summary["objective"] = o.objective;
  summary["algorithm"] = o.algorithm;
  summary["best"] = best;
  summary["evaluations"] = out.evaluations.size();
  summary["reused"] = out.reused;
  summary["failed"] = out.failed;
  summary["stop_reason"] = out.stop_reason;
  summary["wall_s"] = out.wall_s;
  summary["evaluation_s"] = out.evaluation_s;
  write_file_atomically(o.out / "summary.json", summary.dump(2) + "\n");
  if (o.report) write_report(o.out, space, o, out);
  return out;
}

}  // namespace busride::orchestration
