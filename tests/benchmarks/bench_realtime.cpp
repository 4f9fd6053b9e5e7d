// Real-time runs at 1 kHz (issues 10 and 25): `busride run --realtime --deadline-tolerance-ms 0`
// of county29, ISO 8608 class C at 60 km/h, for S seconds per case (60 by default; --seconds S
// or BUSRIDE_BENCH_REALTIME_S), each case with the machine's own wake-up latency measured in the
// same run: a SCHED_FIFO thread of this process sleeping to absolute 1 ms deadlines
// (cyclictest's method; compare with `cyclictest -m -p 80 -i 1000`, rt-tests). That probe is not
// pinned, so it mostly runs on whichever CPU is idle and cannot see a stall of the other one;
// beside it one more probe per CPU, pinned there (`cyclictest -a -t`; `--per-cpu off` leaves them
// out), printed as "per CPU" with the aims judged against them too.
//
// Cases, each without and with --rt-priority 50: every process on Fast DDS, on Cyclone, and mixed
// (Fast DDS, the vehicle on Cyclone), one-way and two-way (front passenger + row 3), and every
// stage co-located in one process (--colocate) on either vendor, as a host process of its own and
// as a thread of the orchestrator's (--colocate-in orchestrator); the floor
// sensor at row 3 fed by `busride emulate-device` over UDP (one line per datagram) and over a
// pty pair at 921600 baud, with its input age; and the closed loop of a rig: a device sending a
// floor sample per 1 ms into --sensor floor:row3=udp and a listener on --output-to
// body:row3=udp, sample k sent → answer k received. Figures, never pass/fail; the aims of issue
// 25 are printed beside them (bursts <= probe wake-ups later than 1 ms; worst lateness <= 2 x the
// probe's maximum; input age p99 <= 3 ms; closed loop p99 <= 5 ms; grant-to-completion p99 <= 150
// us co-located and <= 3 round trips with separate processes, the round trip being the median of
// a `busride dds-ping` of the case's vendors before and after its run, under `chrt -f 50` in the
// --rt-priority cases). "warm-up" is the grant-to-completion maximum of the untimed warm-up
// grants (step 0's first-touch work).
// Every run holds a CPU wake-up latency request of `--cpu-latency-us N` µs (busride run's option,
// default 0: idle CPUs poll), and so does this benchmark for as long as it runs, so the probes and
// the round trips are measured in the machine's state the runs are in, as cyclictest holds its
// own; -1 asks nothing of either (the baseline of docs/realtime-stalls.md §8).
// `--only TEXT` runs the cases whose label contains TEXT. A row ends with how many other
// processes ran on SCHED_FIFO/RR during it (someone else's real-time run on a shared machine
// competes at the same priority; those figures are not the machine's own).
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_util.hpp"
#include "busride/runtime/realtime.hpp"
#include "ping_rtt.hpp"
#include "process_tree.hpp"
#include "realtime_rig.hpp"

namespace {

using busride::test::closed_loop_rig;
using busride::test::figures;
using busride::test::wakeup_probe;
const std::string& exe = busride::bench::busride_exe;
bool per_cpu = true;

// The machine's wake-up latency during a case: the unpinned probe and, with per_cpu, one pinned
// to each CPU.
struct machine_probes {
  figures any;
  std::vector<figures> cpu;
  std::size_t foreign_rt = 0;  // other real-time processes seen during the case
  std::size_t cpu_over_1ms() const {
    std::size_t n = 0;
    for (const auto& f : cpu) n += f.over_1ms;
    return n;
  }
  double cpu_max_us() const {
    double m = 0;
    for (const auto& f : cpu) m = std::max(m, f.max_us);
    return m;
  }
};
// Processes on SCHED_FIFO or SCHED_RR that are not this benchmark's (nor kernel threads): on a
// shared machine someone else's real-time run competes with the case at the same priority, which
// neither the probes (above it) nor --rt-priority (against SCHED_OTHER) take into account. Looked
// for every 200 ms; the case's row names how many were seen.
class foreign_rt_watch {
 public:
  foreign_rt_watch()
      : thread_([this] {
          while (!stop_.load()) {
            try {
              scan();
            } catch (const std::filesystem::filesystem_error&) {
              // /proc could not be listed this time: the next scan looks again
            }
            for (int i = 0; i < 20 && !stop_.load(); ++i)
              std::this_thread::sleep_for(std::chrono::milliseconds(10));
          }
        }) {}
  std::size_t stop() {
    stop_ = true;
    thread_.join();
    return seen_.size();
  }
  ~foreign_rt_watch() {
    if (thread_.joinable()) stop();
  }

 private:
  // Its parent and scheduling policy (fields 4 and 41 of /proc/PID/stat); false if gone.
  static bool read(const std::string& pid, pid_t& ppid, int& policy) {
    const std::string text = busride::test::read_proc_file("/proc/" + pid + "/stat");
    const auto close = text.rfind(')');  // the command name may hold spaces and parentheses
    if (close == std::string::npos) return false;
    std::istringstream rest(text.substr(close + 2));
    std::string field;
    for (int i = 3; rest >> field; ++i) {  // fields from 3 (state)
      if (i == 4) ppid = static_cast<pid_t>(std::atoi(field.c_str()));
      if (i == 41) {
        policy = std::atoi(field.c_str());
        return true;
      }
    }
    return false;
  }
  void scan() {
    const pid_t me = ::getpid();
    const auto descendants = busride::test::live_descendants(me);
    const std::set<pid_t> ours(descendants.begin(), descendants.end());
    std::vector<pid_t> candidates;
    for (const auto& e : std::filesystem::directory_iterator("/proc")) {
      const auto name = e.path().filename().string();
      if (name.find_first_not_of("0123456789") != std::string::npos) continue;
      const pid_t pid = static_cast<pid_t>(std::atoi(name.c_str()));
      pid_t ppid = 0;
      int policy = 0;
      if (pid <= 2 || !read(name, ppid, policy) || (policy != SCHED_FIFO && policy != SCHED_RR))
        continue;
      if (ppid == 2) continue;  // a kernel thread (threaded interrupts)
      if (pid != me && !ours.count(pid)) candidates.push_back(pid);
    }
    // One started by this benchmark after the first listing (a case's device emulator under
    // chrt) is a descendant by now: listed again, it is ours.
    if (candidates.empty()) return;
    const auto later = busride::test::live_descendants(me);
    for (const pid_t pid : candidates)
      if (std::find(later.begin(), later.end(), pid) == later.end()) seen_.insert(pid);
  }
  std::set<pid_t> seen_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class probes {
 public:
  probes() {
    if (per_cpu)
      for (const int c : busride::common::allowed_cpus())
        cpu_.push_back(std::make_unique<wakeup_probe>(80, c));
  }
  machine_probes stop() {
    machine_probes m;
    m.any = any_.stop();
    for (auto& p : cpu_) m.cpu.push_back(p->stop());
    m.foreign_rt = foreign_.stop();
    return m;
  }

 private:
  wakeup_probe any_;
  std::vector<std::unique_ptr<wakeup_probe>> cpu_;
  foreign_rt_watch foreign_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// With a SCHED_FIFO priority > 0: started under `chrt -f` (the emulated device, so that in the
// --rt-priority cases the device is as punctual as a real one, not starved by the run).
std::string command(const std::vector<std::string>& args, const std::string& log, int fifo = 0) {
  std::string cmd = (fifo > 0 ? "chrt -f " + std::to_string(fifo) + " " : std::string()) + exe;
  for (const auto& a : args) cmd += " '" + a + "'";
  return cmd + " >" + log + " 2>&1";
}
int run(const std::vector<std::string>& args, const std::string& log, int fifo = 0) {
  return std::system(command(args, log, fifo).c_str());
}

// Runs `args` while `feed` (started once the sensor listens, if given) plays the device.
int run_with_device(const std::vector<std::string>& args, const std::string& log,
                    const std::function<void()>& feed) {
  std::remove(log.c_str());
  std::thread device;
  if (feed)
    device = std::thread([&] {
      for (int i = 0; i < 800 && slurp(log).find("waiting for the header") == std::string::npos;
           ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      feed();
    });
  const int rc = run(args, log);
  if (device.joinable()) device.join();
  return rc;
}

double num(const nlohmann::json& j, const char* key) {
  if (!j.contains(key)) return std::nan("");
  const auto& v = j.at(key);
  return v.is_string() ? std::atof(v.get<std::string>().c_str()) : v.get<double>();
}

void print_header() {
  std::printf("%-46s | %-27s | %-21s | %-44s | %-9s | %-9s | %-8s | %-20s\n", "case",
              "probe wake-up us p50/p99/max >1ms", "per CPU >1ms/max us",
              "run grant->done us p50/p99/max overruns bursts worst", "aims", "per CPU", "warm-up",
              "input age / loop us p50/p99/max; grant->done aim");
}

// The aim of a case's grant-to-completion p99 (issue 25).
struct latency_aim {
  double max_p99_us = 0;  // co-located: an absolute bound
  double rtt_us = 0;      // separate processes: 3 round trips (< 0: the ping failed)
};

void print_row(const std::string& label, const machine_probes& m, const std::string& dir, int rc,
               const figures* loop = nullptr, const latency_aim& aim = {}) {
  const auto& probe = m.any;
  std::printf("%-46s | %6.0f %6.0f %7.0f %5zu | ", label.c_str(), probe.p50_us, probe.p99_us,
              probe.max_us, probe.over_1ms);
  std::string cpus;
  for (const auto& f : m.cpu) {
    char one[32];
    std::snprintf(one, sizeof one, "%s%zu/%.0f", cpus.empty() ? "" : " ", f.over_1ms, f.max_us);
    cpus += one;
  }
  std::printf("%-21s | ", cpus.empty() ? "-" : cpus.c_str());
  const auto text = slurp(dir + "/summary.json");
  if (rc != 0 || text.find("\"status\": \"complete\"") == std::string::npos) {
    // The case's folder goes at the end: say why here (the run's error, else its last line).
    std::string why;
    if (text.find("\"error\"") != std::string::npos)
      why = nlohmann::json::parse(text).value("error", "");
    if (why.empty()) {
      const auto log = slurp(dir + ".log");
      const auto end = log.find_last_not_of('\n');
      if (end != std::string::npos) {
        const auto begin = log.rfind('\n', end);
        const auto from = begin == std::string::npos ? 0 : begin + 1;
        why = log.substr(from, end + 1 - from);
      }
    }
    std::printf("failed (exit %d): %s\n", rc, why.c_str());
    std::fflush(stdout);
    return;
  }
  const auto s = nlohmann::json::parse(text);
  const auto& lat = s.at("step_latency");
  const auto bursts = s.at("overrun_bursts").size();
  const double worst = num(s, "max_lateness_ms");
  auto aims = [&](std::size_t over_1ms, double max_us) {
    return std::string(bursts <= over_1ms ? "ok" : "MISS") + " " +
           (worst * 1e3 <= 2 * max_us ? "ok" : "MISS");
  };
  const double warm_up =
      s.contains("warm_up_step_latency") ? num(s.at("warm_up_step_latency"), "max_us") : 0;
  std::printf("%6.0f %6.0f %7.0f %6.0f %5zu %7.2fms | %-9s | %-9s | %6.0fus | ", num(lat, "p50_us"),
              num(lat, "p99_us"), num(lat, "max_us"), num(s, "overruns"), bursts, worst,
              aims(probe.over_1ms, probe.max_us).c_str(),
              m.cpu.empty() ? "-" : aims(m.cpu_over_1ms(), m.cpu_max_us()).c_str(), warm_up);
  if (s.contains("sensors") && !s.at("sensors").empty()) {
    const auto& age = s.at("sensors").at(0).at("input_age");
    std::printf("age %.0f/%.0f/%.0f drift %.1fppm warm-up %.0f ", num(age, "p50_us"),
                num(age, "p99_us"), num(age, "max_us"), num(s.at("sensors").at(0), "drift_ppm"),
                num(s, "warm_up_steps"));
  }
  if (loop)
    std::printf("loop %.0f/%.0f/%.0f (%zu answers) ", loop->p50_us, loop->p99_us, loop->max_us,
                loop->count);
  const double p99 = num(lat, "p99_us");
  if (aim.max_p99_us > 0)
    std::printf("p99 <= %.0f us %s", aim.max_p99_us, p99 <= aim.max_p99_us ? "ok" : "MISS");
  if (aim.rtt_us > 0)
    std::printf("rtt %.0f us, p99 %.2f rtt (<= 3 %s)", aim.rtt_us, p99 / aim.rtt_us,
                p99 <= 3 * aim.rtt_us ? "ok" : "MISS");
  else if (aim.rtt_us < 0)
    std::printf("rtt: the ping failed");
  if (m.foreign_rt)
    std::printf(" (%zu other real-time processes ran beside it: figures not the machine's)",
                m.foreign_rt);
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  busride::bench::use_loopback_profiles();
  const char* env = std::getenv("BUSRIDE_BENCH_REALTIME_S");
  std::string seconds = env ? env : "60", only;
  std::string cpu_latency = "0";
  const char* usage =
      "usage: bench_realtime [--seconds S] [--only TEXT] [--per-cpu on|off] [--cpu-latency-us "
      "N|-1]\n";
  for (int i = 1; i < argc; i += 2) {
    const bool help = std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0;
    if (help || i + 1 >= argc) {  // --help, or an option without its value: not a 60 s run
      std::fputs(usage, help ? stdout : stderr);
      return help ? 0 : 2;
    }
    if (std::strcmp(argv[i], "--seconds") == 0)
      seconds = argv[i + 1];
    else if (std::strcmp(argv[i], "--only") == 0)
      only = argv[i + 1];
    else if (std::strcmp(argv[i], "--per-cpu") == 0 &&
             (std::strcmp(argv[i + 1], "on") == 0 || std::strcmp(argv[i + 1], "off") == 0))
      per_cpu = std::strcmp(argv[i + 1], "on") == 0;
    else if (std::strcmp(argv[i], "--cpu-latency-us") == 0)
      cpu_latency = argv[i + 1];
    else {
      std::fputs(usage, stderr);
      return 2;
    }
  }
  const auto steps = static_cast<std::int64_t>(std::llround(std::atof(seconds.c_str()) * 1000));
  const busride::runtime::cpu_latency_request latency(std::atoi(cpu_latency.c_str()));
  const std::string dir = "/tmp/busride-bench-realtime-" + std::to_string(::getpid());
  std::system(("mkdir -p " + dir).c_str());
  std::printf(
      "%s s per case at 1 kHz, --deadline soft --deadline-tolerance-ms 0; probe: SCHED_FIFO "
      "80 thread, absolute 1 ms deadlines; CPU wake-up latency request %s us (%s)\n",
      seconds.c_str(), cpu_latency.c_str(),
      latency.held() ? "held by the runs and this benchmark"
                     : (latency.refusal().empty() ? "none" : latency.refusal().c_str()));
  print_header();
  auto with = [](std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  const std::vector<std::string> scenario{
      "run",         "--preset", "county29",  "--road", "iso8608",      "--iso-class", "C",
      "--speed-kmh", "60",       "--rate-hz", "1000",   "--duration-s", seconds};
  const auto road = with(
      scenario, {"--realtime", "--deadline-tolerance-ms", "0", "--cpu-latency-us", cpu_latency});
  // The recording the emulated devices play: the model's own floor at row 3, not in real time.
  run(with(scenario, {"--seats", "row3", "--timeseries", "--out", dir + "/model"}),
      dir + "/model.log");
  const int port = 43000 + static_cast<int>(::getpid() % 500) * 2;
  int domain_seed = ::getpid();
  const std::string udp = "127.0.0.1:" + std::to_string(port);

  for (const bool prio : {false, true}) {
    const std::vector<std::string> rt =
        prio ? std::vector<std::string>{"--rt-priority", "50"} : std::vector<std::string>{};
    const std::string tag = prio ? " rt50" : "";
    auto wanted = [&](const std::string& label) {
      return only.empty() || label.find(only) != std::string::npos;
    };
    const char* vendors[][3] = {
        {"fast", "fast", "fast"}, {"cyclone", "cyclone", "cyclone"}, {"fast", "cyclone", "mixed"}};
    for (const auto& v : vendors)
      for (const char* coupling : {"one-way", "two-way"}) {
        const std::string label = std::string(v[2]) + " " + coupling + tag;
        if (!wanted(label)) continue;
        const auto out = dir + "/case";
        // The round trip of the case's vendors (the rest, the vehicle) at its priority, on
        // either side of its run (the round trip of this VM drifts within minutes).
        const int fifo = prio ? 50 : 0;
        const double rtt_before = busride::bench::ping_median_us(v[0], v[1], domain_seed, fifo);
        probes probe;
        const int rc =
            run(with(with(road, rt), {"--seats", "front_passenger,row3", "--coupling", coupling,
                                      "--dds", v[0], "--dds-vehicle", v[1], "--out", out}),
                out + ".log");
        const auto woke = probe.stop();
        const double rtt_after = busride::bench::ping_median_us(v[0], v[1], domain_seed, fifo);
        latency_aim aim;
        aim.rtt_us = rtt_before > 0 && rtt_after > 0 ? (rtt_before + rtt_after) / 2
                                                     : std::max(rtt_before, rtt_after);
        print_row(label, woke, out, rc, nullptr, aim);
      }
    // Every stage in one process (--colocate): the grant goes orchestrator → host → orchestrator,
    // over loopback sockets to a host process of its own, or by the vendor's intra-process
    // delivery to a host thread in the orchestrator's process (--colocate-in orchestrator).
    for (const char* where : {"process", "orchestrator"})
      for (const char* vendor : {"fast", "cyclone"})
        for (const char* coupling : {"one-way", "two-way"}) {
          const std::string label = std::string(vendor) + " " + coupling + " colocated" +
                                    (std::string(where) == "process" ? "" : " in orchestrator") +
                                    tag;
          if (!wanted(label)) continue;
          const auto out = dir + "/case";
          probes probe;
          const int rc = run(with(with(road, rt),
                                  {"--seats", "front_passenger,row3", "--coupling", coupling,
                                   "--dds", vendor, "--colocate", "road,vehicle,occupant,evaluator",
                                   "--colocate-in", where, "--out", out}),
                             out + ".log");
          latency_aim aim;
          aim.max_p99_us = 150;
          print_row(label, probe.stop(), out, rc, nullptr, aim);
        }
    const auto sensor_case = with(with(road, rt), {"--seats", "row3", "--dds", "cyclone"});
    if (wanted("udp floor sensor" + tag)) {
      const auto out = dir + "/udp";
      probes probe;
      const int rc =
          run_with_device(with(sensor_case, {"--sensor", "floor:row3=udp:" + udp, "--out", out}),
                          out + ".log", [&] {
                            run({"emulate-device", "--from", dir + "/model/timeseries.csv", "--to",
                                 "udp:" + udp, "--lines-per-write", "1", "--quiet"},
                                dir + "/emulator.log", prio ? 60 : 0);
                          });
      print_row("udp floor sensor" + tag, probe.stop(), out, rc);
    }
    if (wanted("pty floor sensor" + tag)) {
      const auto out = dir + "/pty";
      const std::string a = dir + "/pty-device", b = dir + "/pty-sensor";
      const pid_t socat = ::fork();
      if (socat == 0) {
        const std::string l = "pty,raw,echo=0,link=" + a, r = "pty,raw,echo=0,link=" + b;
        // The pty pair stands in for a cable: under --rt-priority it must not starve either.
        if (prio)
          ::execlp("chrt", "chrt", "-f", "60", "socat", l.c_str(), r.c_str(),
                   static_cast<char*>(nullptr));
        else
          ::execlp("socat", "socat", l.c_str(), r.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
      }
      for (int i = 0; i < 200 && ::access(b.c_str(), F_OK) != 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      probes probe;
      const int rc = run_with_device(
          with(sensor_case, {"--sensor", "floor:row3=serial:" + b + "@921600", "--out", out}),
          out + ".log", [&] {
            run({"emulate-device", "--from", dir + "/model/timeseries.csv", "--to",
                 "serial:" + a + "@921600", "--quiet"},
                dir + "/emulator.log", prio ? 60 : 0);
          });
      print_row("pty floor sensor 921600" + tag, probe.stop(), out, rc);
      ::kill(socat, SIGTERM);
      ::waitpid(socat, nullptr, 0);
    }
    if (wanted("closed loop" + tag)) {
      const auto out = dir + "/loop";
      closed_loop_rig rig(port, port + 1, steps);
      probes probe;
      const int rc = run_with_device(
          with(sensor_case, {"--sensor", "floor:row3=udp:" + udp, "--output-to",
                             "body:row3=udp:127.0.0.1:" + std::to_string(port + 1), "--out", out}),
          out + ".log", [&] {
            rig.start_device();
            rig.wait_device();
          });
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      rig.stop_listening();
      const auto loop = busride::test::summarize(rig.latencies());
      print_row("closed loop udp" + tag, probe.stop(), out, rc, &loop);
    }
  }
  std::system(("rm -rf " + dir).c_str());
  return 0;
}
