// busride optimize [STUDY]: NLopt searches the design parameters (--vary PATH=LO:HI) that
// minimise an objective over the study's scenarios under constraints (issue 28). Every
// evaluation is a sweep of the study with the changed configs, on the sweep's executors.
#include <signal.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <thread>

#include "busride/common/error.hpp"
#include "busride/distributed/pool.hpp"
#include "busride/farm/sweep.hpp"
#include "busride/optim/optimize.hpp"
#include "cli/command.hpp"

namespace busride::cli {
namespace {
namespace fs = std::filesystem;
namespace orch = busride::orchestration;

std::atomic<bool> g_stop{false};
void on_optimize_interrupt(int) {
  g_stop.store(true);
}

struct optimize_cli {
  std::string file;
  std::vector<std::string> vary;
  std::string objective;
  std::vector<std::string> constraints;
  std::string algorithm;
  int max_evals = 0;
  int workers = 1;
  std::uint64_t seed = 0;
  bool seed_given = false;
  std::string out;
  std::string executor = "in-process";
  std::string dds;
  std::string pool = "on";
  std::string progress = "auto";
  bool no_report = false;
};

bool has_command(const std::string& name) {
  return std::any_of(commands().begin(), commands().end(),
                     [&](const command& c) { return c.name == name; });
}

std::string algorithms_help() {
  std::string names;
  for (const auto& n : orch::algorithm_names()) names += (names.empty() ? "" : " | ") + n;
  return names;
}

runner setup(CLI::App& app) {
  auto o = std::make_shared<optimize_cli>();
  app.add_option("study", o->file,
                 "study file; its `optimization` block gives the defaults of the options below");
  app.add_option("--vary", o->vary,
                 "PATH=LO:HI, e.g. occupant.links[seat].stiffness_n_per_m=3000:12000 or "
                 "vehicle.elements[susp_front_*].damping_n_s_per_m=4000:12000 (repeatable)");
  app.add_option("--objective", o->objective,
                 "minimised: mean|max|min(POINT.METRIC) over scenarios and seats, numbers, + - * "
                 "/, modes.body_max_hz; e.g. mean(head.a_w) + 0.5*max(seat.travel_peak_m)");
  app.add_option("--constraint", o->constraints,
                 "EXPR<=V or EXPR>=V (repeatable), e.g. modes.body_max_hz<=2.5");
  app.add_option("--algorithm", o->algorithm,
                 "NLopt algorithm: " + algorithms_help() + " (default " + orch::default_algorithm +
                     "; without constraint support wrapped in AUGLAG)");
  app.add_option("--max-evals", o->max_evals, "evaluations at most (default 60)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--workers,-j", o->workers, "parallel scenarios of one evaluation")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--seed", o->seed, "random seed of crs2 and isres (default 1)")
      ->each([o](const std::string&) { o->seed_given = true; });
  app.add_option("--out,-o", o->out, "output folder (resumable)")->required();
  app.add_option("--executor", o->executor, "in-process | dds (as `busride sweep`)")
      ->check(CLI::IsMember({"dds", "in-process"}))
      ->capture_default_str();
  app.add_option("--dds", o->dds, "DDS vendor passed to `busride run` (fast | cyclone)");
  app.add_option("--pool", o->pool,
                 "dds: on = warm component processes per worker, reused by every evaluation; "
                 "off = a process set per scenario (as `busride sweep`)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_option("--progress", o->progress, "auto (bar on a terminal) | bar | lines | none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
  app.add_flag("--no-report", o->no_report, "skip report.html");
  return [o] {
    if (o->file.empty())
      throw common::input_error("optimize",
                                "name a study file (e.g. configs/studies/seat-design.textproto)");
    const auto st = orch::load_study(o->file);
    const auto& file_opt = st.config.optimization();
    std::vector<std::string> vary = o->vary;
    if (vary.empty()) vary.assign(file_opt.vary().begin(), file_opt.vary().end());
    std::vector<orch::design_parameter> params;
    for (const auto& v : vary) params.push_back(orch::parse_design_parameter(v, "--vary " + v));
    const orch::design_space space(st, params);

    orch::optimize_options so;
    so.out = o->out;
    so.objective = !o->objective.empty() ? o->objective : file_opt.objective();
    so.constraints = o->constraints;
    if (so.constraints.empty())
      so.constraints.assign(file_opt.constraints().begin(), file_opt.constraints().end());
    so.algorithm = !o->algorithm.empty()           ? o->algorithm
                   : !file_opt.algorithm().empty() ? file_opt.algorithm()
                                                   : orch::default_algorithm;
    so.max_evals = o->max_evals > 0           ? o->max_evals
                   : file_opt.max_evals() > 0 ? file_opt.max_evals()
                                              : 60;
    so.seed = o->seed_given ? o->seed : file_opt.seed() ? file_opt.seed() : 1;
    so.workers = o->workers;
    so.report = !o->no_report;
    so.stop = &g_stop;
    std::string mode = o->progress;
    if (mode == "auto") mode = ::isatty(STDERR_FILENO) ? "bar" : "lines";
    so.on_progress = [mode](const orch::optimize_progress& p) {
      if (mode == "none") return;
      const double frac = std::min(1.0, static_cast<double>(p.done) / p.max_evals);
      const std::string best = std::isfinite(p.best) ? fmt::format("{:.5g}", p.best) : "none";
      if (mode == "bar") {
        const int width = 30, filled = static_cast<int>(frac * width + 0.5);
        std::cerr << fmt::format(
                         "\r[{}{}] {}/{} evaluations  best {}  reused {}  failed {}  {:.0f} s  ",
                         std::string(static_cast<std::size_t>(filled), '#'),
                         std::string(static_cast<std::size_t>(width - filled), '.'), p.done,
                         p.max_evals, best, p.reused, p.failed, p.elapsed_s)
                  << std::flush;
      } else {
        std::cerr << fmt::format("evaluation {}/{}: best {}, reused {}, failed {}, {:.1f} s\n",
                                 p.done, p.max_evals, best, p.reused, p.failed, p.elapsed_s);
      }
    };

    std::unique_ptr<orch::scenario_executor> executor;
    if (o->executor == "dds") {
      if (!has_command("run"))
        throw common::input_error("--executor", "dds needs `busride run`, which this build lacks");
      orch::dds_executor_options d;
      d.busride = fs::canonical("/proc/self/exe");
      d.vendor = o->dds;
      d.workers = o->workers;
      d.grant_window = orch::default_grant_window(o->dds);
      executor = o->pool == "on" ? orch::make_pool_executor(d) : orch::make_dds_executor(d);
    } else {
      executor = orch::make_in_process_executor();
    }

    struct sigaction sa {};
    sa.sa_handler = on_optimize_interrupt;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, nullptr);
    ::sigaction(SIGTERM, &sa, nullptr);
    std::cerr << fmt::format(
        "optimize '{}': {} parameter(s), {} scenario(s) per evaluation, {} (max {} "
        "evaluations), executor {}, {} worker(s), out {}\n",
        st.name, space.size(), st.scenarios.size(), so.algorithm, so.max_evals, executor->name(),
        so.workers, o->out);
    const auto r = orch::run_optimize(st, space, *executor, so);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    if (mode == "bar") std::cerr << "\n";
    if (r.interrupted) {
      std::cerr << fmt::format(
          "\ninterrupted after {} evaluation(s), kept in {}; rerun the same "
          "command to resume\n",
          r.evaluations.size(), o->out);
      return 130;
    }
    std::cout << fmt::format("{} evaluation(s) ({} reused, {} failed) in {:.1f} s; stop: {}\n",
                             r.evaluations.size(), r.reused, r.failed, r.wall_s, r.stop_reason);
    if (r.best < 0) {
      std::cout << "no feasible evaluation\n";
      return exit_failure;
    }
    const auto& b = r.evaluations[r.best];
    std::cout << fmt::format("best: evaluation {}, objective {:.6g}\n", b.index, b.objective);
    for (std::size_t k = 0; k < space.size(); ++k)
      std::cout << fmt::format("  {} = {:.6g} (start {:.6g})\n", space.parameters()[k].path.text,
                               b.x[k], r.evaluations.front().x[k]);
    const fs::path out(o->out);
    std::cout << "configs: " << (out / "best").string()
              << "\nsummary: " << (out / "summary.json").string() << "\n";
    if (so.report) std::cout << "report: " << (out / "report.html").string() << "\n";
    return exit_ok;
  };
}

const registration reg{
    "optimize", "search seat and suspension parameters that minimise an objective (NLopt)", setup,
    "busride optimize " BUSRIDE_CONFIG_DIR
    "/studies/seat-design.textproto --constraint 'modes.body_max_hz<=2.5' --max-evals 2 "
    "--out optimize-example"};

}  // namespace
}  // namespace busride::cli
