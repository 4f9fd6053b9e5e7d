// Helper process of the DDS tests: a participant of one vendor that echoes every topic type.
// For each topic X it reads X + "_to_peer" and writes every sample unchanged to X + "_from_peer",
// so a test process of the other vendor checks both directions of the interoperability.
// With --role client it instead writes a step_grant every 20 ms on step_grant_to_peer and counts
// the echoes on step_grant_from_peer (exit 0 only if some came back), to make traffic flow; it
// stops early once echoes came back and --min-seconds passed.
// Usage: test_dds_peer --dds fast|cyclone --domain N --name NAME [--role echo|client] [--seconds S]
//        [--min-seconds M]
// It exits after S seconds (default 30) so a failed test can never leave it running.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "busride/dds/transport.hpp"

namespace dds = busride::dds;

namespace {

template <class T>
struct echo {
  dds::reader<T> in;
  dds::writer<T> out;
  echo(dds::participant& p, const std::string& topic, dds::qos_kind q)
      : in(p.create_reader<T>(topic + "_to_peer", q)),
        out(p.create_writer<T>(topic + "_from_peer", q)) {}
  void pump() {
    T s;
    while (in.take_one(s)) out.write(s);
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string vendor = "cyclone", name = "peer", role = "echo";
  int domain = -1;
  double seconds = 30.0, min_seconds = 0.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--dds")
      vendor = v;
    else if (a == "--domain")
      domain = std::atoi(v.c_str());
    else if (a == "--name")
      name = v;
    else if (a == "--role")
      role = v;
    else if (a == "--seconds")
      seconds = std::atof(v.c_str());
    else if (a == "--min-seconds")
      min_seconds = std::atof(v.c_str());
    else {
      std::fprintf(stderr, "test_dds_peer: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  try {
    auto p = dds::make_participant(dds::parse_vendor(vendor), domain, name);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    if (role == "client") {
      auto out = p->create_writer<dds::step_grant>(std::string(dds::topic::step_grant) + "_to_peer",
                                                   dds::qos_kind::control);
      auto in = p->create_reader<dds::step_grant>(
          std::string(dds::topic::step_grant) + "_from_peer", dds::qos_kind::control);
      long echoes = 0;
      dds::step_grant g{name, 0};
      // Done once echoes came back and it has been up for --min-seconds (the caller looks at its
      // sockets meanwhile); --seconds bounds the wait for a loaded machine's discovery.
      const auto done_after = std::chrono::steady_clock::now() +
                              std::chrono::duration<double>(std::min(min_seconds, seconds));
      while (std::chrono::steady_clock::now() < end &&
             !(echoes > 0 && std::chrono::steady_clock::now() >= done_after)) {
        if (out.matched() > 0) out.write(g), ++g.up_to_step;
        p->wait_for_data(std::chrono::milliseconds(20));
        std::vector<dds::step_grant> got;
        echoes += static_cast<long>(in.take(got));
      }
      std::printf("echoes=%ld\n", echoes);
      return echoes > 0 ? 0 : 1;
    }
    using dds::qos_kind;
    echo<dds::wheel_input> e1(*p, dds::topic::wheel_input, qos_kind::data);
    echo<dds::floor_motion> e2(*p, dds::topic::floor_motion, qos_kind::data);
    echo<dds::seat_force> e3(*p, dds::topic::seat_force, qos_kind::data);
    echo<dds::body_response> e4(*p, dds::topic::body_response, qos_kind::data);
    echo<dds::metric> e5(*p, dds::topic::metric, qos_kind::control);
    echo<dds::step_grant> e6(*p, dds::topic::step_grant, qos_kind::control);
    echo<dds::step_report> e7(*p, dds::topic::step_report, qos_kind::control);
    echo<dds::announcement> e8(*p, dds::topic::announcement, qos_kind::state);
    echo<dds::scenario_assignment> e9(*p, dds::topic::scenario_assignment, qos_kind::state);
    // Matching is seen separately on each side: tell the test once OUR endpoints are matched
    // (volatile samples written before the remote reader matched the writer are lost).
    auto ready = p->create_writer<dds::announcement>("busride_peer_ready", qos_kind::state);
    std::printf("ready\n");
    std::fflush(stdout);
    auto all_matched = [&] {
      return e1.in.matched() && e2.in.matched() && e3.in.matched() && e4.in.matched() &&
             e5.in.matched() && e6.in.matched() && e7.in.matched() && e8.in.matched() &&
             e9.in.matched() && e1.out.matched() && e2.out.matched() && e3.out.matched() &&
             e4.out.matched() && e5.out.matched() && e6.out.matched() && e7.out.matched() &&
             e8.out.matched() && e9.out.matched();
    };
    std::chrono::steady_clock::time_point matched_at{};
    bool announced = false;
    while (std::chrono::steady_clock::now() < end) {
      p->wait_for_data(std::chrono::milliseconds(50));
      if (!announced && all_matched()) {
        const auto now = std::chrono::steady_clock::now();
        if (matched_at == std::chrono::steady_clock::time_point{}) matched_at = now;
        if (now - matched_at >= std::chrono::milliseconds(150)) {
          ready.write({name, "", "test-peer", vendor, 0, "ready"});
          announced = true;
        }
      }
      e1.pump(), e2.pump(), e3.pump(), e4.pump(), e5.pump(), e6.pump(), e7.pump(), e8.pump(),
          e9.pump();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "test_dds_peer: %s\n", e.what());
    return 1;
  }
  return 0;
}
