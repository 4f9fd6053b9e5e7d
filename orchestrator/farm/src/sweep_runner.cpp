#include <fcntl.h>
#include <google/protobuf/text_format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <optional>

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cstring>
#include <set>
#include <span>
#include <sstream>
#include <thread>

#include "busride/chain/chain.hpp"
#include "busride/common/error.hpp"
#include "busride/common/process.hpp"
#include "busride/common/text_config.hpp"
#include "busride/dds/transport.hpp"
#include "busride/farm/scenario_text.hpp"
#include "busride/farm/sweep.hpp"
#include "busride/report/report.hpp"
#include "busride/vehicle/vehicle_model.hpp"
#include "scenario.pb.h"

namespace busride::orchestration {
namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;

shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  int i = 0, n = 0;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t a = 0, b = 0;
    i = std::stoi(text.substr(0, slash), &a);
    n = std::stoi(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw common::input_error("--shard", "expected i/N (e.g. 2/4), got '" + text + "'");
  }
  if (n < 1 || i < 1 || i > n)
    throw common::input_error("--shard", fmt::format("need 1 <= i <= N, got {}/{}", i, n));
  return {i, n};
}

std::vector<std::size_t> shard_selection(std::size_t scenarios, shard part) {
  std::vector<std::size_t> out;
  for (std::size_t k = static_cast<std::size_t>(part.index - 1); k < scenarios;
       k += static_cast<std::size_t>(part.count))
    out.push_back(k);
  return out;
}

namespace {
// The chain's begin() comes right before its first step and end() after its last.
class stepping_clock final : public timeseries_sink {
 public:
  void begin(const std::vector<std::string>&) override { first = clock_type::now(); }
  void row(common::time_ns, std::span<const double>) override {}
  void end() override { last = clock_type::now(); }
  clock_type::time_point first{}, last{};
};
}  // namespace

void write_stepping_file(const fs::path& dir, clock_type::time_point first_step,
                         double stepping_s) {
  write_file_atomically(dir / "stepping.txt",
                        fmt::format("{} {:.9f}\n",
                                    std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        first_step.time_since_epoch())
                                        .count(),
                                    stepping_s));
}

void run_scenario_here(const study_scenario& cell, const fs::path& dir, bool timeseries) {
  // Streamed: metrics (and the series file) as the chain computes its rows.
  std::optional<csv_sink> csv;
  stepping_clock clock;
  std::vector<timeseries_sink*> sinks{&clock};
  if (timeseries) sinks.push_back(&csv.emplace(dir / "timeseries.csv"));
  timeseries_tee out(sinks);
  const auto metrics = run_in_process(cell.spec, out, {.rate = true});
  write_metrics_csv(metrics, dir / "metrics.csv");
  write_stepping_file(dir, clock.first,
                      std::chrono::duration<double>(clock.last - clock.first).count());
  write_file_atomically(dir / "scenario.textproto", to_text(cell.spec));
}

namespace {

// In the child: own process group, default signals, output into dir/log.txt.
void prepare_child(const fs::path& dir) {
  ::setpgid(0, 0);
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  const int fd = ::open((dir / "log.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::close(fd);
  }
}

class in_process_executor final : public scenario_executor {
 public:
  std::string name() const override { return "in-process"; }
  pid_t launch(const study_scenario& cell, const fs::path& dir, int, bool timeseries) override {
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
      int code = 0;
      prepare_child(dir);
      try {
        run_scenario_here(cell, dir, timeseries);
      } catch (const common::input_error& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        code = 2;
      } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        code = 1;
      }
      std::fflush(stderr);
      ::_exit(code);  // no atexit handlers of the parent (test runners, loggers) in the child
    }
    ::setpgid(pid, pid);
    return pid;
  }
};

class dds_executor final : public scenario_executor {
 public:
  explicit dds_executor(dds_executor_options o) : options_(std::move(o)) {
    if (options_.environment.empty()) options_.environment = loopback_dds_environment();
    const std::uint64_t seed =
        options_.domain_seed ? options_.domain_seed : static_cast<std::uint64_t>(::getpid()) * 131u;
    domains_ = worker_domains(std::max(1, options_.workers), seed);
  }
  std::string name() const override { return "dds"; }

  pid_t launch(const study_scenario& cell, const fs::path& dir, int worker,
               bool timeseries) override {
    const int domain = domains_.at(static_cast<std::size_t>(worker) % domains_.size());
    std::vector<std::string> args{options_.busride.string(),
                                  "run",
                                  "--scenario",
                                  (dir / "scenario.textproto").string(),
                                  "--out",
                                  dir.string(),
                                  "--domain",
                                  std::to_string(domain)};
    if (!options_.vendor.empty()) {
      args.push_back("--dds");
      args.push_back(options_.vendor);
    }
    if (timeseries) args.push_back("--timeseries");
    if (options_.secure) args.push_back("--secure");
    args.insert(args.end(), options_.extra_arguments.begin(), options_.extra_arguments.end());
    for (const auto& g : options_.colocate) args.insert(args.end(), {"--colocate", g});
    if (options_.grant_window > 0 && cell.spec.coupling_mode == coupling::one_way) {
      args.push_back("--grant-window");
      args.push_back(std::to_string(options_.grant_window));
    }
    // Environment: ours, with the loopback profile variables replaced by the given ones.
    common::spawn_options o;
    o.environment = common::environment_with(options_.environment);
    // As prepare_child does for the in-process executor: own group, default signals, one log.
    o.own_process_group = true;
    o.default_signals = true;
    o.stdout_file = dir / "log.txt";
    o.stderr_to_stdout = true;
    // The runner waits for and kills its cells by pid, the in-process ones' too.
    return common::spawn(args, o).release();
  }

 private:
  dds_executor_options options_;
  std::vector<int> domains_;
};

struct job {
  std::size_t cell = 0;
  int worker = 0;
  fs::path dir;
  clock_type::time_point started{};
};

// The scenario's timing.textproto from what its run left (stepping.txt) and the sweep's clock;
// none when the run left nothing to time it by.
void write_timing(const fs::path& dir, clock_type::time_point started,
                  clock_type::time_point ended) {
  long long first_ns = 0;
  double stepping_s = 0;
  try {
    std::istringstream in(common::read_text_file(dir / "stepping.txt"));
    if (!(in >> first_ns >> stepping_s)) return;
  } catch (const std::exception&) {
    return;
  }
  const clock_type::time_point first{std::chrono::nanoseconds(first_ns)};
  config::ScenarioTiming t;
  t.set_setup_s(std::chrono::duration<double>(first - started).count());
  t.set_stepping_s(stepping_s);
  t.set_wall_s(std::chrono::duration<double>(ended - started).count());
  std::string text;
  google::protobuf::TextFormat::PrintToString(t, &text);
  write_file_atomically(dir / "timing.textproto", text);
}

std::string read_tail(const fs::path& path, std::size_t max_chars = 2000) {
  try {
    auto text = common::read_text_file(path);
    if (text.size() > max_chars) text = "..." + text.substr(text.size() - max_chars);
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    return text;
  } catch (const std::exception&) {
    return "";
  }
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return fmt::format("exit code {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
  return "unknown status";
}

bool pid_alive(pid_t pid) {
  return pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM);
}

// Removes temporary folders of earlier, interrupted runs (whose owning sweep is gone).
void remove_stale_temporaries(const results_layout& layout) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(layout.scenarios(), ec)) {
    const auto name = e.path().filename().string();
    if (!name.starts_with(".tmp-")) continue;
    const auto dash = name.rfind('-');
    const pid_t owner = static_cast<pid_t>(std::atoi(name.c_str() + dash + 1));
    if (owner != ::getpid() && pid_alive(owner)) continue;  // another live sweep's
    fs::remove_all(e.path(), ec);
  }
}

std::string study_text(const study& st) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(st.config, &text);
  return "# source: " + st.source + "\n" + text;
}

}  // namespace

std::unique_ptr<scenario_executor> make_in_process_executor() {
  return std::make_unique<in_process_executor>();
}

std::unique_ptr<scenario_executor> make_dds_executor(const dds_executor_options& options) {
  return std::make_unique<dds_executor>(options);
}

pid_t scenario_executor::launch(const study_scenario&, const fs::path&, int, bool) {
  throw std::logic_error(name() + ": runs no scenario as a child process of its own");
}

void scenario_executor::start(const study_scenario& cell, const fs::path& dir, int worker,
                              bool timeseries) {
  pids_[worker] = launch(cell, dir, worker, timeseries);
}

std::optional<std::string> scenario_executor::poll(int worker) {
  const auto it = pids_.find(worker);
  if (it == pids_.end()) return "no scenario was started on worker " + std::to_string(worker);
  int status = 0;
  const pid_t r = ::waitpid(it->second, &status, WNOHANG);
  if (r == 0 || (r < 0 && errno == EINTR)) return std::nullopt;
  pids_.erase(it);
  if (r < 0) return std::string("waitpid: ") + std::strerror(errno);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return describe_status(status);
  return std::string();
}

void scenario_executor::stop(const std::vector<int>& workers, double grace_s) {
  // Stop every child's process group (the component processes of a DDS run with it).
  std::vector<pid_t> pids;
  for (const int w : workers)
    if (const auto it = pids_.find(w); it != pids_.end()) pids.push_back(it->second);
  for (const pid_t pid : pids) ::kill(-pid, SIGTERM);
  const auto deadline = clock_type::now() + std::chrono::duration<double>(grace_s);
  for (const pid_t pid : pids) {
    int status = 0;
    while (::waitpid(pid, &status, WNOHANG) == 0) {
      if (clock_type::now() > deadline) {
        ::kill(-pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::kill(-pid, SIGKILL);  // stragglers of the group
  }
  for (const int w : workers) pids_.erase(w);
}

int default_grant_window(const std::string& vendor) {
  return vendor == "cyclone" ? 16 : 256;
}

std::vector<std::pair<std::string, std::string>> loopback_dds_environment() {
  const fs::path dds = fs::path(vehicle::config_dir()) / "dds";
  const auto fast = (dds / "fastdds-loopback.xml").string();
  return {{"CYCLONEDDS_URI", "file://" + (dds / "cyclonedds-loopback.xml").string()},
          {"FASTRTPS_DEFAULT_PROFILES_FILE", fast},
          {"FASTDDS_DEFAULT_PROFILES_FILE", fast}};
}

std::vector<int> worker_domains(int workers, std::uint64_t seed) {
  if (workers < 1 || workers > 100)
    throw common::input_error("--workers", fmt::format("must be in [1, 100], got {}", workers));
  std::vector<int> out;
  std::set<int> used;
  for (std::uint64_t s = seed; static_cast<int>(out.size()) < workers; ++s) {
    const int d = dds::pick_domain_id(s);
    if (dds::is_safe_domain_id(d) && used.insert(d).second) out.push_back(d);
  }
  return out;
}

config::Results write_outputs(const study& st, const results_layout& layout,
                              const std::vector<std::size_t>& selection, bool report) {
  auto results = collect_results(st, layout, selection);
  write_results_csv(results, layout.results_csv());
  write_summary_json(results, layout.summary_json());
  if (report) write_report(st, results, layout);
  return results;
}

sweep_outcome run_sweep(const study& st, scenario_executor& executor, const sweep_options& o) {
  const auto start = clock_type::now();
  const results_layout layout{o.out};
  fs::create_directories(layout.scenarios());
  write_file_atomically(layout.study_file(), study_text(st));
  remove_stale_temporaries(layout);

  sweep_outcome outcome;
  const auto selection = shard_selection(st.scenarios.size(), o.part);
  outcome.selected = selection.size();
  std::vector<std::size_t> queue;
  for (std::size_t i : selection) {
    if (scenario_finished(layout, st.scenarios[i]))
      ++outcome.skipped;
    else
      queue.push_back(i);
  }
  std::reverse(queue.begin(), queue.end());  // pop_back takes them in study order

  sweep_progress progress;
  progress.total = outcome.selected;
  progress.skipped = progress.done = outcome.skipped;
  const int workers = std::max(1, o.workers);
  progress.workers = workers;
  progress.worker_done.assign(static_cast<std::size_t>(workers), 0);
  progress.worker_running.assign(static_cast<std::size_t>(workers), "");
  auto report_progress = [&](const std::string& last, bool ok = false) {
    progress.last_ok = ok;
    progress.elapsed_s = std::chrono::duration<double>(clock_type::now() - start).count();
    const std::size_t ran = outcome.ran + outcome.failed;
    const std::size_t left = progress.total - progress.done - outcome.failed;
    progress.eta_s =
        ran > 0 ? progress.elapsed_s / static_cast<double>(ran) * static_cast<double>(left) / 1.0
                : -1.0;
    if (left == 0) progress.eta_s = 0;
    progress.last = last;
    if (o.on_progress) o.on_progress(progress);
  };
  report_progress("");

  std::vector<job> running;
  std::vector<int> attempts(st.scenarios.size(), 0);
  std::vector<bool> busy(static_cast<std::size_t>(workers), false);
  auto stopped = [&] { return o.stop && o.stop->load(); };

  while (!stopped() && (!queue.empty() || !running.empty())) {
    const std::size_t running_before = running.size();
    while (!queue.empty() && static_cast<int>(running.size()) < workers && !stopped()) {
      const std::size_t cell = queue.back();
      queue.pop_back();
      const auto& c = st.scenarios[cell];
      const int worker =
          static_cast<int>(std::find(busy.begin(), busy.end(), false) - busy.begin());
      const fs::path dir =
          layout.scenarios() / fmt::format(".tmp-{}-{}", c.spec.id, static_cast<long>(::getpid()));
      ++attempts[cell];
      const auto started = clock_type::now();
      try {
        fs::remove_all(dir);
        fs::create_directories(dir);
        write_file_atomically(dir / "scenario.textproto", to_text(c.spec));
        executor.start(c, dir, worker, c.keep_timeseries || o.all_timeseries);
      } catch (const std::exception& e) {
        // A full disk or a vanished folder: this scenario cannot start; the ones running and
        // finished are kept, and the others are still tried.
        std::error_code ec;
        fs::remove_all(dir, ec);
        ++outcome.failed;
        ++progress.failed;
        outcome.failures.push_back(c.spec.id + ": could not be written: " + e.what());
        report_progress(c.spec.id);
        continue;
      }
      busy[static_cast<std::size_t>(worker)] = true;
      progress.worker_running[static_cast<std::size_t>(worker)] = c.spec.id;
      running.push_back({cell, worker, dir, started});
    }
    progress.running = running.size();
    if (running.size() > running_before && o.on_launch) {
      progress.elapsed_s = std::chrono::duration<double>(clock_type::now() - start).count();
      o.on_launch(progress);
    }

    bool reaped = false;
    for (auto it = running.begin(); it != running.end();) {
      const auto ended = executor.poll(it->worker);
      if (!ended) {
        ++it;
        continue;
      }
      reaped = true;
      const auto& c = st.scenarios[it->cell];
      std::string failure = *ended;
      if (failure.empty()) {
        try {
          read_metrics_csv(it->dir / "metrics.csv");  // must be complete and well formed
          if ((c.keep_timeseries || o.all_timeseries) && !fs::exists(it->dir / "timeseries.csv"))
            failure = "no timeseries.csv";
        } catch (const std::exception& e) {
          failure = e.what();
        }
      }
      std::string keep_failure;  // finished, but its folder could not be written or moved
      if (failure.empty()) {
        try {
          write_timing(it->dir, it->started, clock_type::now());
          // The executor may have rewritten it; the finished marker is our exact text.
          write_file_atomically(it->dir / "scenario.textproto", to_text(c.spec));
          const auto final_dir = layout.scenario(c.spec.id);
          fs::remove_all(final_dir);  // a stale result of a changed configuration
          fs::rename(it->dir, final_dir);
        } catch (const std::exception& e) {
          keep_failure = e.what();
        }
      }
      const bool ok = failure.empty() && keep_failure.empty();
      if (ok) {
        ++outcome.ran;
        ++progress.done;
        ++progress.worker_done[static_cast<std::size_t>(it->worker)];
      } else if (!keep_failure.empty()) {
        std::error_code ec;
        fs::remove_all(it->dir, ec);
        ++outcome.failed;
        ++progress.failed;
        outcome.failures.push_back(
            c.spec.id + ": finished, but its results could not be written: " + keep_failure);
      } else if (attempts[it->cell] <= o.retries && !stopped()) {
        // Transient failures (a DDS lease lost on a loaded machine) deserve another try.
        const auto log = read_tail(it->dir / "log.txt", 300);
        std::error_code ec;
        fs::remove_all(it->dir, ec);
        queue.push_back(it->cell);
        ++outcome.retried;
        if (o.on_retry) o.on_retry(c.spec.id + ": " + failure + (log.empty() ? "" : " — " + log));
      } else {
        const auto log = read_tail(it->dir / "log.txt");
        std::error_code ec;
        fs::create_directories(o.out / "failed", ec);
        fs::copy_file(it->dir / "log.txt", o.out / "failed" / (c.spec.id + ".log"),
                      fs::copy_options::overwrite_existing, ec);
        fs::remove_all(it->dir, ec);
        ++outcome.failed;
        ++progress.failed;
        outcome.failures.push_back(c.spec.id + ": " + failure + (log.empty() ? "" : "\n" + log));
      }
      busy[static_cast<std::size_t>(it->worker)] = false;
      progress.worker_running[static_cast<std::size_t>(it->worker)].clear();
      const std::string id = c.spec.id;
      it = running.erase(it);
      progress.running = running.size();
      report_progress(id, ok);
    }
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  if (!running.empty() || stopped()) {
    outcome.interrupted = stopped();
    std::vector<int> workers_running;
    for (const auto& j : running) workers_running.push_back(j.worker);
    executor.stop(workers_running, o.kill_grace_s);
    for (const auto& j : running) {
      std::error_code ec;
      fs::remove_all(j.dir, ec);
    }
  }
  if (!outcome.interrupted) outcome.results = write_outputs(st, layout, selection, o.report);
  outcome.wall_s = std::chrono::duration<double>(clock_type::now() - start).count();
  return outcome;
}

}  // namespace busride::orchestration
