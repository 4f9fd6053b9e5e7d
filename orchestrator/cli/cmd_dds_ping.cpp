// `busride dds-ping`: reliable round trips between two busride processes over the DDS transport
// (loopback profiles by default), to measure what one lockstep exchange costs per vendor.
#include <cstdio>
#include <memory>

#include "busride/common/error.hpp"
#include "busride/dds/ping.hpp"
#include "busride/dds/transport.hpp"
#include "cli/command.hpp"

namespace busride::cli {
namespace {

struct ping_options {
  std::string role;
  std::string dds;
  int domain = 0;
  int count = 1000;
  int warmup = 100;
  double timeout_s = 10.0;
  std::string profile;
};

int run_dds_ping(const ping_options& o) {
  const dds::vendor v = dds::parse_vendor(o.dds);
  dds::validate_domain_id(o.domain, "--domain");
  if (o.count < 1) throw common::input_error("--count", "must be at least 1");
  if (o.warmup < 0) throw common::input_error("--warmup", "must not be negative");
  if (!(o.timeout_s > 0.0 && o.timeout_s < 3600.0))
    throw common::input_error("--timeout", "must be in (0, 3600) s");
  const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(o.timeout_s));
  dds::participant_options popt;
  popt.profile = o.profile;
  auto p = dds::make_participant(v, o.domain, "dds-ping-" + o.role, popt);
  if (o.role == "pong") {
    dds::run_pong(*p, timeout);
    return exit_ok;
  }
  const auto st = dds::run_ping(*p, o.count, o.warmup, timeout);
  std::printf("vendor=%s round_trips=%zu rtt_us median=%.1f p90=%.1f p99=%.1f min=%.1f max=%.1f\n",
              dds::to_string(v), st.rtt_us.size(), st.quantile(0.5), st.quantile(0.9),
              st.quantile(0.99), st.rtt_us.front(), st.rtt_us.back());
  return exit_ok;
}

const registration reg{
    "dds-ping", "DDS round-trip time between two busride processes (loopback profiles)",
    [](CLI::App& sub) -> runner {
      auto o = std::make_shared<ping_options>();
      sub.add_option("--role", o->role, "ping (measures) or pong (echoes)")
          ->check(CLI::IsMember({"ping", "pong"}))
          ->required();
      sub.add_option("--dds", o->dds, "DDS vendor: fast or cyclone")->required();
      sub.add_option("--domain", o->domain, "DDS domain id (0-101 or 215-232)")->required();
      sub.add_option("--count", o->count, "measured round trips (ping)");
      sub.add_option("--warmup", o->warmup, "unmeasured round trips first (ping)");
      sub.add_option("--timeout", o->timeout_s, "seconds to wait for matching and for each echo");
      sub.add_option("--profile", o->profile,
                     "vendor profile instead of the shipped loopback one (configs/dds/)");
      return [o] { return run_dds_ping(*o); };
    },
    "busride dds-ping --role pong --dds fast --domain 7 & busride dds-ping --role ping --dds "
    "cyclone --domain 7"};

}  // namespace
}  // namespace busride::cli
