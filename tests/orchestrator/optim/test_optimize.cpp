// busride optimize (issue 28): the optimum against a brute-force grid, constraints at the
// optimum, resume, a failed evaluation, and the exit-2 cases of the command.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>

#include "busride/common/error.hpp"
#include "busride/optim/optimize.hpp"
#include "test_util.hpp"

namespace orch = busride::orchestration;
namespace fs = std::filesystem;

namespace {

// One short scenario, row 3 on the sine bump: a seat design in a fraction of a second.
const char* seat_study = R"(
name: "seat-test"
sweeps {
  name: "s"
  roads { name: "bump" preset: "sine-bump" }
  speeds_kmh: [40]
  seats: ["row3"]
  points: ["seat", "head"]
  vehicle: "county29"
  occupant: "source-4dof"
  duration_s: 3.5
  timeseries_speed_kmh: -1
}
)";

const char* stiffness = "occupant.links[seat].stiffness_n_per_m=3000:15000";
const char* damping = "occupant.links[seat].damping_n_s_per_m=300:3000";

struct fixture {
  busride::test::temp_dir tmp{"optim"};
  orch::study st;
  std::unique_ptr<orch::design_space> space;
  fixture() {
    busride::test::write_file(tmp.path / "seat.textproto", seat_study);
    st = orch::load_study(tmp.path / "seat.textproto");
    space = std::make_unique<orch::design_space>(
        st, std::vector{orch::parse_design_parameter(stiffness, "t"),
                        orch::parse_design_parameter(damping, "t")});
  }
};

// Fails the scenario launches listed (1-based count), runs the others in process.
class failing_executor : public orch::scenario_executor {
 public:
  explicit failing_executor(std::vector<int> fail) : fail_(std::move(fail)) {}
  std::string name() const override { return "failing"; }
  pid_t launch(const orch::study_scenario& cell, const fs::path& dir, int worker,
               bool timeseries) override {
    if (std::find(fail_.begin(), fail_.end(), ++count_) != fail_.end()) {
      const pid_t pid = ::fork();
      if (pid == 0) ::_exit(3);
      return pid;
    }
    return inner_->launch(cell, dir, worker, timeseries);
  }

 private:
  std::vector<int> fail_;
  int count_ = 0;
  std::unique_ptr<orch::scenario_executor> inner_ = orch::make_in_process_executor();
};

orch::optimize_options options(const fs::path& out, int max_evals) {
  orch::optimize_options o;
  o.out = out;
  o.objective = "mean(head.a_w)";
  o.max_evals = max_evals;
  o.report = false;
  return o;
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace

TEST(optimize, finds_the_optimum_of_a_grid_and_holds_the_constraint) {
  fixture f;
  auto executor = orch::make_in_process_executor();
  // The grid: 7 × 7 over the same bounds, as evaluations of a grid algorithm would see them.
  constexpr int steps = 7;
  std::vector<std::array<double, 4>> grid;  // k, c, objective, constraint metric
  for (int i = 0; i < steps; ++i)
    for (int j = 0; j < steps; ++j) {
      const double k = 3000 + 12000.0 * i / (steps - 1), c = 300 + 2700.0 * j / (steps - 1);
      const auto at =
          f.space->materialise({k, c}, f.tmp.path / fmt::format("grid/{}-{}/cfg", i, j));
      orch::sweep_options so;
      so.out = f.tmp.path / fmt::format("grid/{}-{}", i, j);
      so.report = false;
      const auto r = orch::run_sweep(at, *executor, so);
      ASSERT_EQ(r.failed, 0u);
      const orch::expression head("mean(head.a_w)", "t"), seat("max(seat.a_w)", "t");
      const orch::expression::context ctx{&r.results, {}};
      grid.push_back({k, c, head.evaluate(ctx), seat.evaluate(ctx)});
    }
  // A limit on the seat surface's a_w that cuts the grid: the median of the grid.
  std::vector<double> seat_values;
  for (const auto& g : grid) seat_values.push_back(g[3]);
  std::nth_element(seat_values.begin(), seat_values.begin() + seat_values.size() / 2,
                   seat_values.end());
  const double limit = seat_values[seat_values.size() / 2];
  const std::array<double, 4>* best = nullptr;
  for (const auto& g : grid)
    if (g[3] <= limit && (!best || g[2] < (*best)[2])) best = &g;
  ASSERT_NE(best, nullptr);

  auto o = options(f.tmp.path / "opt", 40);
  o.constraints = {fmt::format("max(seat.a_w) <= {:.17g}", limit)};
  const auto r = orch::run_optimize(f.st, *f.space, *executor, o);
  ASSERT_GE(r.best, 0);
  const auto& b = r.evaluations[static_cast<std::size_t>(r.best)];
  // The constraint holds at the reported optimum (g <= 0) and the optimum is at least as good as
  // the grid's, in the grid's cell (one step of each parameter).
  ASSERT_EQ(b.constraints.size(), 1u);
  EXPECT_LE(b.constraints[0], 1e-9);
  EXPECT_LE(b.objective, (*best)[2] * 1.005) << "grid best k " << (*best)[0] << " c " << (*best)[1];
  EXPECT_NEAR(b.x[0], (*best)[0], 12000.0 / (steps - 1) * 1.01);
  EXPECT_NEAR(b.x[1], (*best)[1], 2700.0 / (steps - 1) * 1.01);
  // The start is the shipped design, and best/ holds a study that loads.
  EXPECT_EQ(r.evaluations.front().x, (std::vector<double>{7000, 900}));
  // best/ holds a study that a sweep runs, and it gives the reported optimum again.
  const auto best_study = orch::load_study(o.out / "best/study.textproto");
  orch::sweep_options so;
  so.out = f.tmp.path / "best-sweep";
  so.report = false;
  const auto again = orch::run_sweep(best_study, *executor, so);
  ASSERT_EQ(again.failed, 0u);
  const orch::expression head("mean(head.a_w)", "t");
  EXPECT_DOUBLE_EQ(head.evaluate({&again.results, {}}), b.objective);
  EXPECT_TRUE(fs::exists(o.out / "summary.json"));
}

TEST(optimize, a_rerun_reuses_the_evaluations_and_continues) {
  fixture f;
  auto executor = orch::make_in_process_executor();
  const auto o = options(f.tmp.path / "opt", 5);
  const auto first = orch::run_optimize(f.st, *f.space, *executor, o);
  ASSERT_EQ(first.evaluations.size(), 5u);
  EXPECT_EQ(first.reused, 0);
  const auto rows = lines_of(o.out / "evaluations.csv");
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0],
            "index,occupant.links[seat].stiffness_n_per_m,occupant.links[seat].damping_n_s_per_m,"
            "objective,status");
  // A scenario would fail now: a rerun must not run any.
  failing_executor fails_all({1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
  const auto again = orch::run_optimize(f.st, *f.space, fails_all, o);
  EXPECT_EQ(again.reused, 5);
  EXPECT_EQ(again.failed, 0);
  EXPECT_EQ(lines_of(o.out / "evaluations.csv"), rows);
  // More evaluations: the first five reused, the rest run.
  auto more = o;
  more.max_evals = 8;
  const auto longer = orch::run_optimize(f.st, *f.space, *executor, more);
  EXPECT_EQ(longer.evaluations.size(), 8u);
  EXPECT_EQ(longer.reused, 5);
  // Another optimisation in the same folder is refused.
  auto other = o;
  other.constraints = {"max(seat.a_w) <= 1"};
  EXPECT_THROW((void)orch::run_optimize(f.st, *f.space, *executor, other),
               busride::common::input_error);
}

TEST(optimize, a_failed_evaluation_is_recorded_with_a_penalty) {
  fixture f;
  failing_executor executor({2});  // the second evaluation's scenario
  const auto o = options(f.tmp.path / "opt", 6);
  const auto r = orch::run_optimize(f.st, *f.space, executor, o);
  ASSERT_EQ(r.evaluations.size(), 6u);
  EXPECT_EQ(r.failed, 1);
  EXPECT_EQ(r.evaluations[1].status.rfind("failed", 0), 0u) << r.evaluations[1].status;
  EXPECT_GT(r.evaluations[1].objective, r.evaluations[0].objective);
  EXPECT_NE(r.best, 1);
  const auto rows = lines_of(o.out / "evaluations.csv");
  ASSERT_EQ(rows.size(), 7u);
  EXPECT_NE(rows[2].find(",failed: "), std::string::npos) << rows[2];
}

TEST(optimize, expressions) {
  busride::config::Results res;
  auto* s = res.add_results();
  for (const auto& [point, v] :
       std::vector<std::pair<std::string, double>>{{"head", 1}, {"head", 3}}) {
    auto* m = s->add_metrics();
    m->set_point(point);
    m->set_metric("a_w");
    m->set_value(v);
  }
  const orch::expression::context c{&res, [] { return 2.0; }};
  EXPECT_DOUBLE_EQ(orch::expression("mean(head.a_w) + 0.5*max(head.a_w)", "t").evaluate(c), 3.5);
  EXPECT_DOUBLE_EQ(orch::expression("-(min(head.a_w) - 4) / 2", "t").evaluate(c), 1.5);
  EXPECT_DOUBLE_EQ(orch::parse_constraint("modes.body_max_hz <= 2.5", "t").value(c), -0.5);
  EXPECT_DOUBLE_EQ(orch::parse_constraint("max(head.a_w)>=1", "t").value(c), -2);
  try {
    (void)orch::expression("max(seat.travel_peak_m)", "--constraint").evaluate(c);
    FAIL() << "no error";
  } catch (const busride::common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("'seat.travel_peak_m' (known metrics: head.a_w)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(orch::expression("mean(head)", "t"), busride::common::input_error);
  EXPECT_THROW(orch::expression("avg(head.a_w)", "t"), busride::common::input_error);
  EXPECT_THROW(orch::parse_constraint("max(head.a_w) < 1", "t"), busride::common::input_error);
}

TEST(optimize_cli, bad_path_bound_and_metric_exit_2) {
  busride::test::temp_dir tmp("optim-cli");
  busride::test::write_file(tmp.path / "seat.textproto", seat_study);
  const auto exe = busride::test::busride_exe().string();
  const auto study = (tmp.path / "seat.textproto").string();
  const auto out = (tmp.path / "out").string();
  std::string output;
  EXPECT_EQ(busride::test::run_process({exe, "optimize", study, "--vary",
                                        "occupant.links[seat].stifness_n_per_m=1000:2000",
                                        "--objective", "mean(head.a_w)", "--out", out},
                                       output),
            2);
  EXPECT_NE(output.find("closest valid paths: occupant.links[seat].stiffness_n_per_m"),
            std::string::npos)
      << output;
  EXPECT_EQ(busride::test::run_process({exe, "optimize", study, "--vary",
                                        "occupant.links[seat].stiffness_n_per_m=-10:2000",
                                        "--objective", "mean(head.a_w)", "--out", out},
                                       output),
            2);
  EXPECT_NE(output.find("cannot be negative"), std::string::npos) << output;
  EXPECT_EQ(busride::test::run_process({exe, "optimize", study, "--vary",
                                        "vehicle.elements[susp_middle_*].stiffness_n_per_m=1:2",
                                        "--objective", "mean(head.a_w)", "--out", out},
                                       output),
            2);
  EXPECT_NE(output.find("matches no element"), std::string::npos) << output;
  EXPECT_EQ(
      busride::test::run_process(
          {exe, "optimize", study, "--vary", stiffness, "--objective", "mean(head.a_w)",
           "--constraint", "max(seat.no_such_metric_m) <= 0.04", "--out", out, "--max-evals", "2"},
          output),
      2);
  EXPECT_NE(output.find("no run produced metric 'seat.no_such_metric_m' (known metrics:"),
            std::string::npos)
      << output;
}
