// Helper process of the intruder tests (issue 14): a participant that is NOT part of a run, on the
// run's domain, that reads every busride topic and — with --forge — writes, for every sample of
// the run it reads, a forged one with the run's id, the same step and seats and other values
// (and step grants ahead of the orchestrator's). With --credentials DIR --identity ID it presents
// DDS Security credentials (e.g. of a CA other than the run's). With --inject it also writes,
// unprompted, a metric of the run (scenario "forged") every 20 ms.
// Usage: test_dds_intruder --dds fast|cyclone --domain N --run RUN [--forge] [--inject]
//        [--seconds S] [--credentials DIR --identity ID]
// Prints "read=R forged=F matched=M" (samples of RUN it read from others, forged samples it
// wrote, the most readers of other participants any of its writers matched) when it ends: after S
// seconds (default 30) or on SIGTERM, so a failed test never leaves it running.
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "busride/dds/security.hpp"
#include "busride/dds/transport.hpp"

namespace dds = busride::dds;

namespace {

std::atomic<bool> stop{false};
void on_term(int) {
  stop = true;
}

long read_count = 0, forged_count = 0;
int most_matched = 0;
bool matches_own = true;  // dds::matches_own_participant of the vendor

// What a forger changes: every number it can see.
void falsify(std::vector<double>& v) {
  for (auto& x : v) x = x * 3 + 0.25;
}
void falsify(dds::wheel_input& s) {
  falsify(s.elevation_m);
}
void falsify(dds::floor_motion& s) {
  falsify(s.z_m), falsify(s.z_dot_mps), falsify(s.z_ddot_mps2);
}
void falsify(dds::seat_force& s) {
  falsify(s.force_n);
}
void falsify(dds::body_response& s) {
  falsify(s.acc_mps2), falsify(s.seat_force_n);
}
void falsify(dds::metric& s) {
  s.value = s.value * 3 + 0.25;
}
void falsify(dds::step_grant& s) {
  if (s.up_to_step >= 0) s.up_to_step += 1000;  // grant far ahead
}
void falsify(dds::step_report& s) {
  s.message = "forged";
}
void falsify(dds::announcement& s) {
  s.pid = 1;
}
void falsify(dds::scenario_assignment& s) {
  s.steps = s.steps / 2 + 1;
}

template <class T>
struct tap {
  dds::reader<T> in;
  dds::writer<T> out;
  tap(dds::participant& p, const char* topic, dds::qos_kind q)
      : in(p.create_reader<T>(topic, q)), out(p.create_writer<T>(topic, q)) {}
  void pump(const dds::participant& p, const std::string& run, bool forge) {
    // Its own reader of the topic may be matched too (same participant): only others count.
    most_matched = std::max(most_matched, out.matched() - (matches_own ? 1 : 0));
    T s;
    std::string sender;
    while (in.take_one(s, &sender)) {
      if (s.run != run || p.peer_name(sender) == p.name()) continue;  // not its own
      ++read_count;
      if (!forge) continue;
      falsify(s);
      out.write(s);
      ++forged_count;
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string vendor = "fast", run, credentials, identity = "intruder";
  int domain = -1;
  double seconds = 30.0;
  bool forge = false, inject = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const std::string v = i + 1 < argc ? argv[i + 1] : "";
    if (a == "--forge" || a == "--inject") {
      (a == "--forge" ? forge : inject) = true;
      continue;
    }
    if (a == "--dds")
      vendor = v;
    else if (a == "--domain")
      domain = std::atoi(v.c_str());
    else if (a == "--run")
      run = v;
    else if (a == "--seconds")
      seconds = std::atof(v.c_str());
    else if (a == "--credentials")
      credentials = v;
    else if (a == "--identity")
      identity = v;
    else {
      std::fprintf(stderr, "test_dds_intruder: unknown option %s\n", a.c_str());
      return 2;
    }
    ++i;
  }
  ::signal(SIGTERM, on_term);
  try {
    dds::participant_options options;
    if (!credentials.empty()) options.security = dds::credentials_of(credentials, identity);
    auto p =
        dds::make_participant(dds::parse_vendor(vendor), domain, identity + "@" + run, options);
    matches_own = dds::matches_own_participant(dds::parse_vendor(vendor));
    using dds::qos_kind;
    tap<dds::wheel_input> t1(*p, dds::topic::wheel_input, qos_kind::data);
    tap<dds::floor_motion> t2(*p, dds::topic::floor_motion, qos_kind::data);
    tap<dds::seat_force> t3(*p, dds::topic::seat_force, qos_kind::data);
    tap<dds::body_response> t4(*p, dds::topic::body_response, qos_kind::data);
    tap<dds::metric> t5(*p, dds::topic::metric, qos_kind::control);
    tap<dds::step_grant> t6(*p, dds::topic::step_grant, qos_kind::control);
    tap<dds::step_grant> t7(*p, dds::topic::run_control, qos_kind::control);
    tap<dds::step_grant> t6b(*p, dds::topic::lead_grant, qos_kind::control);
    tap<dds::step_report> t8(*p, dds::topic::step_report, qos_kind::control);
    tap<dds::announcement> t9(*p, dds::topic::announcement, qos_kind::state);
    tap<dds::scenario_assignment> t10(*p, dds::topic::scenario_assignment, qos_kind::state);
    std::printf("listening\n");
    std::fflush(stdout);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    dds::metric injected{run, "forged", "front_passenger", "head", "a_w", 99.0, "m/s^2"};
    auto next_injection = std::chrono::steady_clock::now();
    while (!stop && std::chrono::steady_clock::now() < end) {
      p->wait_for_data(std::chrono::milliseconds(20));
      if (inject && std::chrono::steady_clock::now() >= next_injection) {
        t5.out.write(injected);
        ++forged_count;
        next_injection = std::chrono::steady_clock::now() + std::chrono::milliseconds(20);
      }
      t1.pump(*p, run, forge), t2.pump(*p, run, forge), t3.pump(*p, run, forge);
      t4.pump(*p, run, forge), t5.pump(*p, run, forge), t6.pump(*p, run, forge);
      t6b.pump(*p, run, forge), t7.pump(*p, run, forge), t8.pump(*p, run, forge);
      t9.pump(*p, run, forge);
      t10.pump(*p, run, forge);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "test_dds_intruder: %s\n", e.what());
    std::printf("read=%ld forged=%ld matched=%d\n", read_count, forged_count, most_matched);
    return 1;
  }
  std::printf("read=%ld forged=%ld matched=%d\n", read_count, forged_count, most_matched);
  return 0;
}
