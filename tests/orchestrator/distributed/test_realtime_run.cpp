// A real-time loop a rig can close (issue 25): what summary.json reports about the timing of a
// real-time run. Behaviour only (never how fast): the figures must agree with each other.
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>

#include "realtime_rig.hpp"
#include "test_run_helpers.hpp"

namespace fs = std::filesystem;
using namespace busride::test;

namespace {

nlohmann::json read_json(const fs::path& p) {
  return nlohmann::json::parse(slurp(p));
}

// At 20 times real time (50 µs a step, below a DDS round trip) with tolerance 0 most steps are
// late: the histogram holds every timed step, the buckets above 0 hold the overruns, and the
// bursts cover exactly the overrun steps, each its worst lateness within the run's worst.
TEST(RealtimeRun, SummaryHistogramAndBurstsAddUpToTheStepsAndTheOverruns) {
  const auto dir = fresh_dir("rt-summary");
  std::string log;
  ASSERT_EQ(run({"run", "--seats", "row3", "--duration-s", "0.3", "--realtime", "20",
                 "--deadline-tolerance-ms", "0", "--out", (dir / "out").string()},
                dir, log),
            0)
      << log;
  const auto s = read_json(dir / "out" / "summary.json");
  const auto steps = std::stoll(s.at("steps").get<std::string>());
  const auto overruns = std::stoll(s.at("overruns").get<std::string>());
  ASSERT_GT(overruns, 0) << s.dump(1);
  std::int64_t total = 0, above = 0;
  double last_upper = -1;
  for (const auto& b : s.at("lateness_histogram")) {
    const double upper = b.at("upper_us").get<double>();
    EXPECT_GT(upper, last_upper);  // fixed, increasing bounds
    last_upper = upper;
    total += b.at("count").get<std::int64_t>();
    if (upper > 0) above += b.at("count").get<std::int64_t>();
  }
  // Every step but step 0 and the warm-up (step 1, the first do_step) is timed.
  const auto warm_up = s.at("warm_up_steps").get<std::int64_t>();
  EXPECT_EQ(warm_up, 1);
  EXPECT_EQ(total, steps - warm_up);
  EXPECT_EQ(above, overruns);
  // Grant to completion of the warm-up's grants (steps 0 and 1) is apart from the timed ones'
  // (strict lockstep: a grant per step).
  const auto count = [&](const char* key) {
    return std::stoll(s.at(key).at("count").get<std::string>());
  };
  EXPECT_EQ(count("warm_up_step_latency"), 2);
  EXPECT_EQ(count("step_latency"), steps - warm_up);
  std::int64_t in_bursts = 0, last_end = -1;
  double worst = 0;
  for (const auto& b : s.at("overrun_bursts")) {
    const auto first = b.at("first_step").get<std::int64_t>();
    const auto n = b.at("steps").get<std::int64_t>();
    EXPECT_GT(first, last_end + 1);  // bursts are maximal: a gap between any two
    EXPECT_GE(n, 1);
    last_end = first + n - 1;
    EXPECT_LE(last_end, steps);
    in_bursts += n;
    worst = std::max(worst, b.at("worst_lateness_ms").get<double>());
  }
  EXPECT_EQ(in_bursts, overruns);
  EXPECT_DOUBLE_EQ(worst, s.at("max_lateness_ms").get<double>());
  EXPECT_NE(log.find("worst overrun burst: "), std::string::npos) << log;
}

// At 1 x real time the 1 s windows exist and their factors bracket the run's.
TEST(RealtimeRun, SummaryHasTheRealTimeFactorOfEachSecondWindow) {
  const auto dir = fresh_dir("rt-windows");
  std::string log;
  ASSERT_EQ(run({"run", "--seats", "row3", "--duration-s", "2.2", "--realtime", "--out",
                 (dir / "out").string()},
                dir, log),
            0)
      << log;
  const auto s = read_json(dir / "out" / "summary.json");
  const double lo = s.at("realtime_factor_window_min").get<double>();
  const double hi = s.at("realtime_factor_window_max").get<double>();
  EXPECT_GT(lo, 0);
  EXPECT_LE(lo, hi);
}

// Issue 25: no heap allocation on the step path after warm-up. Every process kind — road,
// vehicle, occupant, evaluator, a floor sensor and a device sink, one-way and two-way, and a host
// of co-located stages — counts the allocations on its stepping thread from each step's wake-up
// to the end of what follows its report (the runtime's malloc hook, alloc_counter.hpp) over the
// steps 1000 .. last: busride makes none, on either vendor. What the vendors' own write calls
// allocate inside their libraries is counted apart (vendor_step_allocations) and printed; where
// it comes from is in docs/realtime-stalls.md.
TEST(RealtimeRun, NoProcessKindAllocatesOnItsStepsAfterWarmUp) {
  const auto dir = fresh_dir("rt-allocs");
  std::string log;
  const std::vector<std::string> scenario{"--seats", "front_passenger,row3", "--duration-s", "1.5",
                                          "--realtime"};
  ASSERT_EQ(run({"run", "--seats", "front_passenger,row3", "--duration-s", "1.5", "--timeseries",
                 "--out", (dir / "model").string()},
                dir, log),
            0)
      << log;
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases{
      {"beside a sensor and a sink",
       {"--floor-from-csv", (dir / "model" / "timeseries.csv").string(), "--floor-seat", "row3",
        "--output-to", "body:row3=file:" + (dir / "body.csv").string()}},
      {"two-way", {"--coupling", "two-way"}},
      {"co-located two-way",
       {"--coupling", "two-way", "--colocate", "road,vehicle,occupant,evaluator"}},
      // On its own thread in the orchestrator's process, the orchestrator's pass for the report
      // runs inside the report's write: counted with the host's step.
      {"co-located in the orchestrator",
       {"--coupling", "two-way", "--colocate", "road,vehicle,occupant,evaluator", "--colocate-in",
        "orchestrator"}},
  };
  for (const std::string vendor : {"cyclone", "fast"})
    for (const auto& [label, extra] : cases) {
      SCOPED_TRACE(vendor + " " + label);
      auto args = std::vector<std::string>{"run"};
      args.insert(args.end(), scenario.begin(), scenario.end());
      args.insert(args.end(), extra.begin(), extra.end());
      args.insert(args.end(), {"--dds", vendor, "--out", (dir / "out").string()});
      ASSERT_EQ(run(args, dir, log), 0) << log;
      const auto s = read_json(dir / "out" / "summary.json");
      const auto steps = std::stoll(s.at("steps").get<std::string>());
      std::set<std::string> kinds;
      for (const auto& c : s.at("components")) {
        kinds.insert(c.at("kind").get<std::string>());
        const auto counted = std::stoll(c.at("steps_counted").get<std::string>());
        if (counted == 0) GTEST_SKIP() << "allocations are not counted in this build";
        EXPECT_EQ(counted, steps - 999) << c.dump();
        const auto allocs = std::stoll(c.at("step_allocations").get<std::string>());
        const auto id = c.at("component").get<std::string>();
        EXPECT_EQ(allocs, 0) << id << " allocated " << allocs << " times over " << counted
                             << " steps after warm-up (BUSRIDE_ALLOC_TRAP=N prints where)";
        std::printf("%-8s %-26s %-32s %lld of busride, %s in the vendor's calls over %lld steps\n",
                    vendor.c_str(), label.c_str(), id.c_str(), allocs,
                    c.at("vendor_step_allocations").get<std::string>().c_str(), counted);
      }
      if (label == cases[0].first) {
        for (const char* k : {"road", "vehicle", "occupant", "evaluator", "sensor", "sink"})
          EXPECT_TRUE(kinds.count(k)) << k << " missing from " << s.at("components").dump();
      }
    }
}

// The closed loop of a rig (issue 25): a device sends a floor sample per 1 ms into the run's
// sensor, a listener reads the occupant's answer for the same seat back; every step is answered,
// exactly once (how fast is the benchmark's business). Also with every stage co-located in the
// orchestrator's process, the sensor and the sink processes of their own.
TEST(RealtimeRun, TheClosedLoopAnswersEveryStep) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> layouts{
      {"separate", {}},
      {"in-orchestrator",
       {"--colocate", "road,vehicle,occupant,evaluator", "--colocate-in", "orchestrator"}},
  };
  int port = 44000 + static_cast<int>(::getpid() % 1000) * 4;
  for (const auto& [name, layout] : layouts) {
    SCOPED_TRACE(name);
    const auto dir = fresh_dir("rt-loop-" + name);
    const int base = port;
    port += 2;
    const std::int64_t steps = 1500;
    closed_loop_rig rig(base, base + 1, steps);
    std::vector<std::string> args{
        "run",         "--seats",
        "row3",        "--duration-s",
        "1.5",         "--realtime",
        "--sensor",    "floor:row3=udp:127.0.0.1:" + std::to_string(base),
        "--output-to", "body:row3=udp:127.0.0.1:" + std::to_string(base + 1),
        "--out",       (dir / "out").string()};
    args.insert(args.end(), layout.begin(), layout.end());
    const auto ch = start(args, dir / "log.txt");
    for (int i = 0; i < 2000 && slurp(ch.log).find("waiting for the header") == std::string::npos;
         ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    rig.start_device();
    rig.wait_device();
    const int rc = wait_for(ch, std::chrono::seconds(60));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the last datagrams
    rig.stop_listening();
    ASSERT_EQ(rc, 0) << slurp(ch.log);
    std::int64_t missing = 0, doubled = 0;
    for (const int n : rig.answers()) missing += n == 0, doubled += n > 1;
    EXPECT_EQ(missing, 0);
    EXPECT_EQ(doubled, 0);
    EXPECT_EQ(rig.latencies().size(), static_cast<std::size_t>(steps + 1));
  }
}

// Bad values of the real-time options are usage errors naming the option; live sensors go at
// their own pace, so a FACTOR other than 1 is refused with them.
TEST(RealtimeRun, BadRealTimeOptionsAreNamed) {
  const auto dir = fresh_dir("rt-options");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--rt-priority", "100"}, "--rt-priority"},
      {{"--input-margin-ms", "-1"}, "--input-margin-ms"},
      {{"--spin-us", "-5"}, "--spin-us"},
      {{"--cpu-latency-us", "-2"}, "--cpu-latency-us"},
      {{"--realtime", "2", "--sensor", "floor:row3=udp:127.0.0.1:9"}, "FACTOR must be 1"},
  };
  for (const auto& [extra, message] : cases) {
    std::vector<std::string> args{
        "run", "--seats", "row3", "--duration-s", "0.1", "--out", (dir / "out").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    std::string log;
    EXPECT_EQ(run(args, dir, log), 2) << log;
    EXPECT_NE(log.find(message), std::string::npos) << log;
  }
}

// A real-time run asks the kernel for CPU wake-ups within --cpu-latency-us (0 by default) while it
// runs, and summary.json says what it asked and whether the kernel took it (root can write the
// device); -1 asks nothing, and a run that is not in real time asks nothing either.
TEST(RealtimeRun, ARealTimeRunHoldsTheCpuLatencyRequestUnlessToldNot) {
  const auto dir = fresh_dir("rt-cpu-latency");
  const bool writable = ::access("/dev/cpu_dma_latency", W_OK) == 0;
  const std::vector<std::pair<std::vector<std::string>, std::int64_t>> cases{
      {{"--realtime"}, 0},
      {{"--realtime", "--cpu-latency-us", "-1"}, -1},
      {{"--realtime", "--cpu-latency-us", "50"}, 50},
      {{"--cpu-latency-us", "0"}, -1},  // not in real time
  };
  for (const auto& [extra, expected] : cases) {
    std::vector<std::string> args{
        "run", "--seats", "row3", "--duration-s", "0.1", "--out", (dir / "out").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    std::string log;
    ASSERT_EQ(run(args, dir, log), 0) << log;
    const auto s = read_json(dir / "out" / "summary.json");
    EXPECT_EQ(s.at("cpu_latency_us").get<std::int64_t>(), expected) << extra.back();
    EXPECT_EQ(s.at("cpu_latency_held").get<bool>(), expected >= 0 && writable) << extra.back();
    // Asked and refused: the run says so, and goes on.
    if (expected >= 0 && !writable) {
      EXPECT_NE(log.find("--cpu-latency-us"), std::string::npos) << log;
    }
  }
}

// --rt-priority: every process of the run on SCHED_FIFO with its memory locked; where the
// privilege is missing the run stops with a message naming it.
TEST(RealtimeRun, RtPriorityRunsOrNamesTheMissingPrivilege) {
  const auto dir = fresh_dir("rt-prio");
  std::string log;
  const int rc = run({"run", "--seats", "row3", "--duration-s", "0.3", "--realtime",
                      "--rt-priority", "10", "--spin-us", "50", "--out", (dir / "out").string()},
                     dir, log);
  if (rc != 0) {
    EXPECT_NE(log.find("--rt-priority 10: "), std::string::npos) << log;
    EXPECT_TRUE(log.find("CAP_SYS_NICE") != std::string::npos ||
                log.find("CAP_IPC_LOCK") != std::string::npos)
        << log;
  } else {
    EXPECT_NE(slurp(dir / "out" / "summary.json").find("\"status\": \"complete\""),
              std::string::npos);
  }
}

}  // namespace
