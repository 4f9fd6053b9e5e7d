#include "busride/dds/ping.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace busride::dds {
namespace {

struct endpoints {
  writer<wheel_input> out;
  reader<wheel_input> in;
};

endpoints connect(participant& p, bool is_ping, std::chrono::nanoseconds timeout) {
  endpoints e{
      p.create_writer<wheel_input>(is_ping ? "busride_ping" : "busride_pong", qos_kind::control),
      p.create_reader<wheel_input>(is_ping ? "busride_pong" : "busride_ping", qos_kind::control)};
  if (!p.wait_until([&] { return e.out.matched() >= 1 && e.in.matched() >= 1; }, timeout))
    throw std::runtime_error(std::string(is_ping ? "ping" : "pong") +
                             ": no peer matched on domain " + std::to_string(p.domain_id()));
  return e;
}

}  // namespace

double ping_stats::quantile(double f) const {
  if (rtt_us.empty()) return 0.0;
  const auto i = static_cast<std::size_t>(f * static_cast<double>(rtt_us.size() - 1) + 0.5);
  return rtt_us[std::min(i, rtt_us.size() - 1)];
}

void run_pong(participant& p, std::chrono::nanoseconds timeout) {
  auto e = connect(p, false, timeout);
  std::vector<wheel_input> got;
  for (;;) {
    if (!p.wait_for_data(timeout)) throw std::runtime_error("pong: nothing received in time");
    got.clear();
    e.in.take(got);
    for (const auto& s : got) {
      e.out.write(s);
      if (s.k < 0) {
        e.out.wait_for_acks(timeout);
        return;
      }
    }
  }
}

ping_stats run_ping(participant& p, int count, int warmup, std::chrono::nanoseconds timeout) {
  using clock = std::chrono::steady_clock;
  auto e = connect(p, true, timeout);
  wheel_input s;
  s.run = "dds-ping";
  s.elevation_m = {0.0, 0.0, 0.0, 0.0};  // a realistic payload: four tyre contacts
  s.elevation_rate_mps = {0.0, 0.0, 0.0, 0.0};
  ping_stats st;
  st.rtt_us.reserve(static_cast<std::size_t>(std::max(count, 0)));
  std::vector<wheel_input> got;
  for (int i = 0; i < warmup + count; ++i) {
    s.k = i;
    const auto t0 = clock::now();
    const auto deadline = t0 + timeout;
    e.out.write(s);
    bool echoed = false;
    while (!echoed) {
      // A warm-up sample is written again until its echo comes: a Fast DDS writer's first
      // samples can be dropped by a Cyclone reader for a while after the match (transport.hpp).
      const bool resend = i < warmup;
      const auto wait = resend ? std::chrono::nanoseconds(std::chrono::milliseconds(100)) : timeout;
      if (!p.wait_for_data(wait)) {
        if (!resend || clock::now() > deadline)
          throw std::runtime_error("ping: no echo of sample " + std::to_string(i) + " in time");
        e.out.write(s);
        continue;
      }
      got.clear();
      e.in.take(got);
      for (const auto& r : got) echoed = echoed || r.k == i;
    }
    if (i >= warmup)
      st.rtt_us.push_back(std::chrono::duration<double, std::micro>(clock::now() - t0).count());
  }
  s.k = -1;
  e.out.write(s);
  e.out.wait_for_acks(timeout);
  std::sort(st.rtt_us.begin(), st.rtt_us.end());
  return st;
}

}  // namespace busride::dds
