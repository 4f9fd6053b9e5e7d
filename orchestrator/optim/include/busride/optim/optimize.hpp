#pragma once
// `busride optimize` (issue 28): NLopt searches the design parameters of a study; every
// evaluation runs the study's scenarios as a sweep (same executors, same workers) and rates an
// objective and constraints built from the metrics the runs produce.
#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "busride/farm/sweep.hpp"
#include "busride/optim/parameters.hpp"
#include "scenario.pb.h"

namespace busride::orchestration {

// An expression over the results of one evaluation: numbers, + - * / and parentheses,
// mean|max|min(POINT.METRIC) over every scenario and seat, and modes.body_max_hz (the highest
// sprung-mass frequency of the QCVN 09:2015 check, as `busride modes` gives it).
class expression {
 public:
  // Throws common::input_error naming `where` on a syntax error.
  expression(const std::string& text, const std::string& where);
  ~expression();
  expression(expression&&) noexcept;
  expression& operator=(expression&&) noexcept;

  struct context {
    const config::Results* results = nullptr;
    std::function<double()> body_max_hz;
  };
  // Throws common::input_error naming the metric and the metrics the runs produce when a
  // POINT.METRIC is in none of the results.
  double evaluate(const context& c) const;
  bool uses_modes() const;
  const std::string& text() const { return text_; }

  struct node;

 private:
  std::string text_;
  std::string where_;
  std::unique_ptr<node> root_;
};

// EXPR <= V (or >= V): held as g = EXPR - V <= 0 (V - EXPR for >=).
struct constraint {
  std::string text;
  expression lhs;
  double bound = 0;
  bool upper = true;                                 // <=
  double value(const expression::context& c) const;  // g
};
constraint parse_constraint(const std::string& text, const std::string& where);

// Names of the algorithms (bobyqa, cobyla, ...); default_algorithm is cobyla: local,
// derivative-free and holds inequality constraints itself.
const std::vector<std::string>& algorithm_names();
inline constexpr const char* default_algorithm = "cobyla";

struct evaluation {
  int index = 0;
  std::vector<double> x;
  double objective = 0;
  std::vector<double> constraints;  // g (<= 0 holds)
  std::string status;               // ok | failed: reason
  bool reused = false;              // taken from evaluations.csv of an earlier run
  bool feasible() const;
};

struct optimize_progress {
  int done = 0, max_evals = 0, reused = 0, failed = 0;
  double best = 0;  // best feasible objective so far (NaN while none)
  double elapsed_s = 0;
};

struct optimize_options {
  std::filesystem::path out;
  std::string objective;
  std::vector<std::string> constraints;
  std::string algorithm = default_algorithm;
  int max_evals = 60;
  int workers = 1;
  std::uint64_t seed = 1;
  double xtol_rel = 1e-3;  // of the normalised parameters (each bound range is [0, 1])
  bool report = true;
  std::function<void(const optimize_progress&)> on_progress;
  const std::atomic<bool>* stop = nullptr;
};

struct optimize_outcome {
  std::vector<evaluation> evaluations;  // in call order
  int best = -1;                        // index into evaluations (feasible, least objective)
  std::string stop_reason;
  double wall_s = 0;        // the whole optimisation
  double evaluation_s = 0;  // inside the evaluations (the sweeps)
  int reused = 0, failed = 0;
  bool interrupted = false;
  config::Results start_results, best_results;
};

// Layout of DIR: evaluations.csv, evaluations/NNNN/ (one sweep each), best/, summary.json,
// report.html. Throws common::input_error for a bad objective, constraint, algorithm or a
// DIR/evaluations.csv of another optimisation.
optimize_outcome run_optimize(const study& st, const design_space& space,
                              scenario_executor& executor, const optimize_options& options);

}  // namespace busride::orchestration
