// The sweep's DDS executor on warm pools (pool.hpp): a pool process per worker slot, forked from
// the sweep (which holds no DDS participant), told its scenarios over a pipe, one line each, and
// answering one line per scenario.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <thread>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/distributed/pool.hpp"
#include "busride/farm/results.hpp"
#include "busride/farm/scenario_text.hpp"

namespace busride::orchestration {
namespace fs = std::filesystem;
namespace {

using clock_type = std::chrono::steady_clock;

// The options of `busride run` a sweep passes on (calibrate: a recorded floor at one seat), as
// the run's setup has them; any other is refused by name.
void apply_extra_arguments(const std::vector<std::string>& args, distributed_setup& d) {
  std::string csv, seat;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const auto& a = args[i];
    if (i + 1 >= args.size())
      throw common::input_error("pool executor", "option '" + a + "' without a value");
    const auto& v = args[++i];
    if (a == "--floor-from-csv")
      csv = fs::absolute(v).string();
    else if (a == "--floor-seat")
      seat = v;
    else if (a == "--floor-column")
      d.sensor_column = v;
    else
      throw common::input_error("pool executor",
                                "cannot pass '" + a +
                                    "' to its runs (only --floor-from-csv, --floor-seat and "
                                    "--floor-column); use --pool off");
  }
  if (csv.empty() != seat.empty())
    throw common::input_error("--floor-from-csv/--floor-seat", "give both or neither");
  if (!csv.empty()) d.sensor_csv[seat] = csv;
}

// One line of the protocol: no newline or tab inside a field.
std::string one_line(std::string text) {
  for (auto& ch : text)
    if (ch == '\n' || ch == '\t' || ch == '\r') ch = ' ';
  return text;
}

// On a socket: a peer that is gone is an error (EPIPE), not a SIGPIPE.
bool write_all(int fd, const std::string& text) {
  std::size_t at = 0;
  while (at < text.size()) {
    const auto n = ::send(fd, text.data() + at, text.size() - at, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    at += static_cast<std::size_t>(n);
  }
  return true;
}

// Its standard output and error (spdlog's, the pool's own) into the scenario's log.txt.
void log_into(const fs::path& file) {
  std::fflush(stdout);
  std::fflush(stderr);
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return;
  ::dup2(fd, STDOUT_FILENO);
  ::dup2(fd, STDERR_FILENO);
  ::close(fd);
}

// The component processes' own output, after a failed run, for the scenario's log.
void append_component_logs(const fs::path& log_dir, const fs::path& log) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(log_dir, ec)) {
    std::string text;
    try {
      text = common::read_text_file(e.path());
    } catch (const std::exception&) {
      continue;
    }
    if (text.size() > 4000) text = "..." + text.substr(text.size() - 4000);
    std::fprintf(stderr, "--- %s ---\n%s", e.path().filename().c_str(), text.c_str());
  }
  std::fflush(stderr);
  (void)log;
}

// Runs the scenario of `dir` on the pool as `busride run --scenario dir/scenario.textproto --out
// dir` would, with its files. Returns the protocol's answer: "0", or "1\t<why>" ("2": bad input).
std::string run_one(component_pool& pool, const dds_executor_options& options, const fs::path& dir,
                    bool timeseries, const fs::path& log_dir) {
  config::RunSummary summary;
  try {
    distributed_setup d;
    d.s = load_scenario((dir / "scenario.textproto").string());
    d.timeseries = timeseries;
    if (options.grant_window > 0 && d.s.coupling_mode == coupling::one_way)
      d.grant_window = options.grant_window;
    apply_extra_arguments(options.extra_arguments, d);
    for (const auto& g : options.colocate)
      d.colocate.push_back(common::colocation_group(g, "--colocate " + g));
    // A replayed floor (calibrate) stands in for the vehicle at its seat: its stages stay apart.
    if (options.colocate.empty() && !options.separate && d.sensor_csv.empty())
      d.colocate.push_back(common::colocation_group(pool_colocation, "the pool's co-location"));
    std::optional<csv_sink> series;
    if (timeseries) series.emplace(dir / "timeseries.csv");
    const auto r = pool.run(d, series ? &*series : nullptr, &summary);
    write_metrics_csv(r.metrics, dir / "metrics.csv");
    write_stepping_file(dir, r.first_grant, r.stepping_s);
    summary.set_metrics_csv((dir / "metrics.csv").string());
    write_summary_json(summary, dir / "summary.json");
    spdlog::info("run {} (domain {}): {} steps in {:.3f} s, {} metrics", r.run_id, r.domain,
                 r.steps, r.wall_s, r.metrics.size());
    return "0";
  } catch (const std::exception& e) {
    const bool bad_input = dynamic_cast<const common::input_error*>(&e) != nullptr;
    std::fprintf(stderr, "error: %s\n", e.what());
    if (summary.status() == "failed") {
      try {
        write_summary_json(summary, dir / "summary.json");
      } catch (const std::exception&) {
      }
    }
    append_component_logs(log_dir, dir / "log.txt");
    return std::string(bad_input ? "2" : "1") + "\t" + one_line(e.what());
  }
}

// The pool process: reads "<timeseries 0|1>\t<dir>" lines on its socket until the sweep closes
// it, answering each.
[[noreturn]] void pool_process(int sock, const dds_executor_options& options, int domain,
                               int worker) {
  const int in = sock, out = sock;
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlives the sweep
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
  ::signal(SIGPIPE, SIG_IGN);
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  for (const auto& [name, value] : options.environment) ::setenv(name.c_str(), value.c_str(), 1);
  int code = 0;
  std::string tmpl = (fs::temp_directory_path() / "busride-pool-XXXXXX").string();
  const fs::path log_dir = ::mkdtemp(tmpl.data()) ? fs::path(tmpl) : fs::path();
  try {
    pool_options po;
    po.name = fmt::format("sweep{}w{}", static_cast<long>(::getppid()), worker);
    po.domain = domain;
    po.default_vendor =
        options.vendor.empty() ? dds::vendor::fast : dds::parse_vendor(options.vendor);
    po.executable = options.busride.string();
    po.log_dir = log_dir;
    component_pool pool(po);
    std::string buffer;
    char chunk[4096];
    for (;;) {
      const auto eol = buffer.find('\n');
      if (eol == std::string::npos) {
        const auto n = ::read(in, chunk, sizeof chunk);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;  // the sweep is done with it
        buffer.append(chunk, static_cast<std::size_t>(n));
        continue;
      }
      const std::string line = buffer.substr(0, eol);
      buffer.erase(0, eol + 1);
      const auto tab = line.find('\t');
      if (tab == std::string::npos) continue;
      const fs::path dir = line.substr(tab + 1);
      log_into(dir / "log.txt");
      const auto answer = run_one(pool, options, dir, line.substr(0, tab) == "1", log_dir);
      std::fflush(stdout);
      std::fflush(stderr);
      if (!write_all(out, answer + "\n")) break;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: pool of worker %d: %s\n", worker, e.what());
    code = 1;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  std::error_code ec;
  if (!log_dir.empty()) fs::remove_all(log_dir, ec);
  ::_exit(code);  // no atexit handlers of the sweep in the pool process
}

class pool_executor final : public scenario_executor {
 public:
  explicit pool_executor(dds_executor_options o) : options_(std::move(o)) {
    if (options_.environment.empty()) options_.environment = loopback_dds_environment();
    if (options_.secure)
      throw common::input_error("--secure",
                                "the pool runs no DDS Security (a run's credentials are made per "
                                "run): use --pool off");
    if (!options_.vendor.empty()) (void)dds::parse_vendor(options_.vendor);
    const std::uint64_t seed =
        options_.domain_seed ? options_.domain_seed : static_cast<std::uint64_t>(::getpid()) * 131u;
    domains_ = worker_domains(std::max(1, options_.workers), seed);
    workers_.resize(domains_.size());
  }
  ~pool_executor() override {
    // Its input closed, a pool process ends its components and exits.
    for (auto& w : workers_) close_fds(w);
    const auto deadline = clock_type::now() + std::chrono::seconds(3);
    for (auto& w : workers_) reap_by(w, deadline);
  }
  std::string name() const override { return "dds (pool)"; }

  void start(const study_scenario&, const fs::path& dir, int worker, bool timeseries) override {
    auto& w = slot(worker);
    const auto line = fmt::format("{}\t{}\n", timeseries ? 1 : 0, dir.string());
    if (w.pid <= 0) fork_pool(worker);
    if (!write_all(w.sock, line)) {
      // It died while idle (its components die with it): a new one takes the scenario.
      reap(w);
      fork_pool(worker);
      if (!write_all(w.sock, line))
        throw std::runtime_error(fmt::format("the pool process of worker {} took no scenario: {}",
                                             worker, std::strerror(errno)));
    }
    w.busy = true;
  }

  std::optional<std::string> poll(int worker) override {
    auto& w = slot(worker);
    if (!w.busy) return "no scenario was started on worker " + std::to_string(worker);
    char chunk[4096];
    for (;;) {
      const auto n = ::recv(w.sock, chunk, sizeof chunk, MSG_DONTWAIT);
      if (n > 0) {
        w.buffer.append(chunk, static_cast<std::size_t>(n));
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
      // End of file: the pool process is gone.
      const auto pid = w.pid;
      const int status = reap(w);
      return fmt::format("the pool process of worker {} (pid {}) {}", worker,
                         static_cast<long>(pid), common::describe_status(status));
    }
    const auto eol = w.buffer.find('\n');
    if (eol == std::string::npos) return std::nullopt;
    const std::string line = w.buffer.substr(0, eol);
    w.buffer.erase(0, eol + 1);
    w.busy = false;
    if (line == "0") return std::string();
    const auto tab = line.find('\t');
    return fmt::format("exit code {}: {}", line.substr(0, tab),
                       tab == std::string::npos ? "" : line.substr(tab + 1));
  }

  void stop(const std::vector<int>& workers, double grace_s) override {
    for (const int worker : workers) {
      auto& w = slot(worker);
      if (w.pid > 0) ::kill(-w.pid, SIGTERM);
    }
    const auto deadline = clock_type::now() + std::chrono::duration_cast<clock_type::duration>(
                                                  std::chrono::duration<double>(grace_s));
    for (const int worker : workers) reap_by(slot(worker), deadline);
  }

 private:
  struct worker_process {
    pid_t pid = -1;
    int sock = -1;  // our end of its socket
    std::string buffer;
    bool busy = false;
  };
  // Waits for a pool process that is gone or going; its status.
  static int reap(worker_process& w) {
    int status = 0;
    if (w.pid > 0) ::waitpid(w.pid, &status, 0);
    w.pid = -1;
    w.busy = false;
    w.buffer.clear();
    close_fds(w);
    return status;
  }
  // Waits for a pool process until `deadline` (it was told to end), then SIGKILLs its group;
  // the slot is free after.
  static void reap_by(worker_process& w, clock_type::time_point deadline) {
    while (w.pid > 0 && ::waitpid(w.pid, nullptr, WNOHANG) == 0) {
      if (clock_type::now() > deadline) {
        ::kill(-w.pid, SIGKILL);
        ::waitpid(w.pid, nullptr, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    w.pid = -1;
    w.busy = false;
    w.buffer.clear();
    close_fds(w);
  }
  worker_process& slot(int worker) {
    return workers_.at(static_cast<std::size_t>(worker) % workers_.size());
  }
  static void close_fds(worker_process& w) {
    if (w.sock >= 0) ::close(w.sock);
    w.sock = -1;
  }
  void fork_pool(int worker) {
    int sv[2];
    // CLOEXEC: the component processes (exec'd) hold neither end; the pool processes (forked)
    // close the other workers' below, so each sees its own sweep end close.
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
      throw std::runtime_error(std::string("socketpair: ") + std::strerror(errno));
    std::fflush(stdout);
    std::fflush(stderr);
    const int domain = domains_.at(static_cast<std::size_t>(worker) % domains_.size());
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(sv[0]);
      ::close(sv[1]);
      throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    }
    if (pid == 0) {
      ::setpgid(0, 0);
      ::close(sv[0]);
      for (auto& other : workers_) close_fds(other);
      pool_process(sv[1], options_, domain, worker);
    }
    ::setpgid(pid, pid);
    ::close(sv[1]);
    auto& w = slot(worker);
    w.pid = pid;
    w.sock = sv[0];
    w.buffer.clear();
  }

  dds_executor_options options_;
  std::vector<int> domains_;
  std::vector<worker_process> workers_;
};

}  // namespace

std::unique_ptr<scenario_executor> make_pool_executor(const dds_executor_options& options) {
  return std::make_unique<pool_executor>(options);
}

}  // namespace busride::orchestration
