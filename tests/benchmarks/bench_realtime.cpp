// Real-time runs at 1 kHz (issues 10 and 25): `busride run --realtime --deadline-tolerance-ms 0`
// of county29, ISO 8608 class C at 60 km/h, for S seconds per case (60 by default; --seconds S
// or BUSRIDE_BENCH_REALTIME_S), each case with the machine's own wake-up latency measured in the
// same run: a SCHED_FIFO thread of this process sleeping to absolute 1 ms deadlines
// (cyclictest's method; compare with `cyclictest -m -p 80 -i 1000`, rt-tests).
//
// Cases, each without and with --rt-priority 50: every process on Fast DDS, on Cyclone, and mixed
// (Fast DDS, the vehicle on Cyclone), one-way and two-way (front passenger + row 3), and every
// stage co-located in one process (--colocate) on either vendor; the floor
// sensor at row 3 fed by `busride emulate-device` over UDP (one line per datagram) and over a
// pty pair at 921600 baud, with its input age; and the closed loop of a rig: a device sending a
// floor sample per 1 ms into --sensor floor:row3=udp and a listener on --output-to
// body:row3=udp, sample k sent → answer k received. Figures, never pass/fail; the aims of issue
// 25 are printed beside them (bursts <= probe wake-ups later than 1 ms; worst lateness <= 2 x the
// probe's maximum; input age p99 <= 3 ms; closed loop p99 <= 5 ms; grant-to-completion p99 <= 150
// us co-located and <= 3 round trips with separate processes, the round trip being the median of
// a `busride dds-ping` of the case's vendors before and after its run, under `chrt -f 50` in the
// --rt-priority cases).
// `--only TEXT` runs the cases whose label contains TEXT.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_util.hpp"
#include "ping_rtt.hpp"
#include "realtime_rig.hpp"

namespace {

using busride::test::closed_loop_rig;
using busride::test::figures;
using busride::test::wakeup_probe;
const std::string& exe = busride::bench::busride_exe;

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
  std::printf("%-30s | %-27s | %-44s | %-16s | %-20s\n", "case",
              "probe wake-up us p50/p99/max >1ms",
              "run grant->done us p50/p99/max overruns bursts worst", "aims: bursts lat",
              "input age / loop us p50/p99/max; grant->done aim");
}

// The aim of a case's grant-to-completion p99 (issue 25).
struct latency_aim {
  double max_p99_us = 0;  // co-located: an absolute bound
  double rtt_us = 0;      // separate processes: 3 round trips (< 0: the ping failed)
};

void print_row(const std::string& label, const figures& probe, const std::string& dir, int rc,
               const figures* loop = nullptr, const latency_aim& aim = {}) {
  std::printf("%-30s | %6.0f %6.0f %7.0f %5zu | ", label.c_str(), probe.p50_us, probe.p99_us,
              probe.max_us, probe.over_1ms);
  const auto text = slurp(dir + "/summary.json");
  if (rc != 0 || text.find("\"status\": \"complete\"") == std::string::npos) {
    std::printf("failed (exit %d): see %s.log\n", rc, dir.c_str());
    std::fflush(stdout);
    return;
  }
  const auto s = nlohmann::json::parse(text);
  const auto& lat = s.at("step_latency");
  const auto bursts = s.at("overrun_bursts").size();
  const double worst = num(s, "max_lateness_ms");
  std::printf("%6.0f %6.0f %7.0f %6.0f %5zu %7.2fms | %-4s %-4s | ", num(lat, "p50_us"),
              num(lat, "p99_us"), num(lat, "max_us"), num(s, "overruns"), bursts, worst,
              bursts <= probe.over_1ms ? "ok" : "MISS",
              worst * 1e3 <= 2 * probe.max_us ? "ok" : "MISS");
  if (s.contains("sensors") && !s.at("sensors").empty()) {
    const auto& age = s.at("sensors").at(0).at("input_age");
    std::printf("age %.0f/%.0f/%.0f drift %.1fppm warm-up %.0f ", num(age, "p50_us"),
                num(age, "p99_us"), num(age, "max_us"), num(s.at("sensors").at(0), "drift_ppm"),
                num(s, "warm_up_steps"));
  }
  if (loop)
    std::printf("loop %.0f/%.0f/%.0f (%zu answers)", loop->p50_us, loop->p99_us, loop->max_us,
                loop->count);
  const double p99 = num(lat, "p99_us");
  if (aim.max_p99_us > 0)
    std::printf("p99 <= %.0f us %s", aim.max_p99_us, p99 <= aim.max_p99_us ? "ok" : "MISS");
  if (aim.rtt_us > 0)
    std::printf("rtt %.0f us, p99 %.2f rtt (<= 3 %s)", aim.rtt_us, p99 / aim.rtt_us,
                p99 <= 3 * aim.rtt_us ? "ok" : "MISS");
  else if (aim.rtt_us < 0)
    std::printf("rtt: the ping failed");
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  busride::bench::use_loopback_profiles();
  const char* env = std::getenv("BUSRIDE_BENCH_REALTIME_S");
  std::string seconds = env ? env : "60", only;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--seconds") == 0)
      seconds = argv[i + 1];
    else if (std::strcmp(argv[i], "--only") == 0)
      only = argv[i + 1];
    else {
      std::fprintf(stderr, "usage: bench_realtime [--seconds S] [--only TEXT]\n");
      return 2;
    }
  }
  const auto steps = static_cast<std::int64_t>(std::llround(std::atof(seconds.c_str()) * 1000));
  const std::string dir = "/tmp/busride-bench-realtime-" + std::to_string(::getpid());
  std::system(("mkdir -p " + dir).c_str());
  std::printf(
      "%s s per case at 1 kHz, --deadline soft --deadline-tolerance-ms 0; probe: SCHED_FIFO "
      "80 thread, absolute 1 ms deadlines\n",
      seconds.c_str());
  print_header();
  const std::vector<std::string> road{"run",       "--preset",    "county29",
                                      "--road",    "iso8608",     "--iso-class",
                                      "C",         "--speed-kmh", "60",
                                      "--rate-hz", "1000",        "--duration-s",
                                      seconds,     "--realtime",  "--deadline-tolerance-ms",
                                      "0"};
  auto with = [](std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  // The recording the emulated devices play: the model's own floor at row 3.
  auto record = road;
  record.erase(record.end() - 3, record.end());  // not in real time
  run(with(record, {"--seats", "row3", "--timeseries", "--out", dir + "/model"}),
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
        wakeup_probe probe;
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
    // Every stage in one process (--colocate): the grant goes orchestrator → host → orchestrator.
    for (const char* vendor : {"fast", "cyclone"})
      for (const char* coupling : {"one-way", "two-way"}) {
        const std::string label = std::string(vendor) + " " + coupling + " colocated" + tag;
        if (!wanted(label)) continue;
        const auto out = dir + "/case";
        wakeup_probe probe;
        const int rc = run(with(with(road, rt), {"--seats", "front_passenger,row3", "--coupling",
                                                 coupling, "--dds", vendor, "--colocate",
                                                 "road,vehicle,occupant,evaluator", "--out", out}),
                           out + ".log");
        latency_aim aim;
        aim.max_p99_us = 150;
        print_row(label, probe.stop(), out, rc, nullptr, aim);
      }
    const auto sensor_case = with(with(road, rt), {"--seats", "row3", "--dds", "cyclone"});
    if (wanted("udp floor sensor" + tag)) {
      const auto out = dir + "/udp";
      wakeup_probe probe;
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
      wakeup_probe probe;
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
      wakeup_probe probe;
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
