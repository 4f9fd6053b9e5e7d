// Tests of the DDS transport against facts that do not depend on this code: RTPS port rules,
// equality of what was sent, the 2 s death-detection requirement, and the kernel's own view of
// sockets and interface counters (the network rule: loopback only).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "busride/common/error.hpp"
#include "busride/dds/transport.hpp"

extern char** environ;

namespace dds = busride::dds;
using namespace std::chrono_literals;

namespace {

// A child process, killed and reaped when the handle goes (a failed test leaves nothing behind).
class child {
 public:
  explicit child(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  pid_t pid() const { return pid_; }
  void kill_now() { ::kill(pid_, SIGKILL); }
  // Exit status, waiting at most `timeout`; -1 if it had to be killed.
  int wait(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    int st = 0;
    while (std::chrono::steady_clock::now() < end) {
      if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
      }
      std::this_thread::sleep_for(20ms);  // reaping only, not a synchronisation
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
};

// A domain per test and per test process, so parallel runs on one host do not meet.
int test_domain(int slot) {
  return dds::pick_domain_id(static_cast<std::uint64_t>(::getpid()) * 13 + slot);
}

std::vector<std::string> peer_args(dds::vendor v, int domain, const std::string& name,
                                   const std::string& role = "echo", double seconds = 20) {
  return {BUSRIDE_DDS_PEER,
          "--dds",
          dds::to_string(v),
          "--domain",
          std::to_string(domain),
          "--name",
          name,
          "--role",
          role,
          "--seconds",
          std::to_string(seconds)};
}

// Known Fast DDS 2.9 -> Cyclone 0.10 behaviour: a Cyclone volatile reader that has matched a Fast
// writer can still drop that writer's first samples (it syncs on a later heartbeat, ~3 s). Until
// a probe written on a topic has come back, that topic is not in sync; probes carry this run id.
constexpr const char* probe_run = "probe";
template <class T>
bool is_probe(const T& s) {
  return s.run == probe_run;
}
template <class T>
void drop_probes(std::vector<T>& v) {
  std::erase_if(v, [](const T& s) { return is_probe(s); });
}

std::string to_peer(const char* t) {
  return std::string(t) + "_to_peer";
}
std::string from_peer(const char* t) {
  return std::string(t) + "_from_peer";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
TEST(dds_names, parse_vendor_accepts_both_and_rejects_others) {
  EXPECT_EQ(dds::parse_vendor("fast"), dds::vendor::fast);
  EXPECT_EQ(dds::parse_vendor("FastDDS"), dds::vendor::fast);
  EXPECT_EQ(dds::parse_vendor("cyclone"), dds::vendor::cyclone);
  EXPECT_EQ(dds::parse_vendor("cyclonedds"), dds::vendor::cyclone);
  try {
    dds::parse_vendor("opendds");
    FAIL() << "no exception";
  } catch (const busride::common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("opendds"), std::string::npos);
  }
}

// RTPS ports of domain d: from PB + DG*d = 7400 + 250 d (multicast discovery) up to
// 7400 + 250 d + d3 (11) + PG (2) * 31 for 32 participants. Safe iff all of them are below the
// Linux ephemeral range 32768..60999, or all above it and at most 65535.
TEST(dds_domain, safe_ids_are_exactly_those_whose_ports_avoid_the_ephemeral_range) {
  for (int d = -5; d < 300; ++d) {
    const int lowest = 7400 + 250 * d, highest = 7400 + 250 * d + 11 + 2 * 31;
    const bool expected = d >= 0 && (highest < 32768 || (lowest > 60999 && highest <= 65535));
    EXPECT_EQ(dds::is_safe_domain_id(d), expected) << "domain " << d;
  }
  EXPECT_THROW(dds::validate_domain_id(150), busride::common::input_error);
  EXPECT_EQ(dds::validate_domain_id(232), 232);
}

TEST(dds_domain, pick_covers_all_120_safe_ids) {
  std::set<int> seen;
  for (std::uint64_t s = 0; s < 1000; ++s) {
    const int d = dds::pick_domain_id(s);
    ASSERT_TRUE(dds::is_safe_domain_id(d)) << d;
    seen.insert(d);
  }
  EXPECT_EQ(seen.size(), 120u);
}

TEST(dds_profile, missing_explicit_profile_is_an_input_error_naming_the_file) {
  for (auto v : {dds::vendor::fast, dds::vendor::cyclone}) {
    dds::participant_options o;
    o.profile = "/nonexistent/busride-profile.xml";
    try {
      dds::make_participant(v, test_domain(0), "x", o);
      FAIL() << "no exception for " << dds::to_string(v);
    } catch (const busride::common::input_error& e) {
      EXPECT_NE(std::string(e.what()).find("/nonexistent/busride-profile.xml"), std::string::npos);
    }
  }
}

TEST(dds_profile, bad_domain_is_an_input_error) {
  EXPECT_THROW(dds::make_participant(dds::vendor::fast, 120, "x"), busride::common::input_error);
  EXPECT_THROW(dds::make_participant(dds::vendor::cyclone, -1, "x"), busride::common::input_error);
}

// ---------------------------------------------------------------------------------------------
// Interoperability: this process (vendor A) writes one distinctive sample of every topic type,
// a peer process (vendor B) takes it and writes it back; what returns must equal what was sent.
struct vendor_pair {
  dds::vendor local, peer;
};
class dds_exchange : public ::testing::TestWithParam<vendor_pair> {};

TEST_P(dds_exchange, every_topic_type_round_trips_with_equal_content) {
  const auto [local, remote] = GetParam();
  const int domain = test_domain(1 + static_cast<int>(local) * 2 + static_cast<int>(remote));
  child peer(peer_args(remote, domain, "echo-peer"));
  ASSERT_GT(peer.pid(), 0);
  auto p = dds::make_participant(local, domain, "exchange-test");
  using q = dds::qos_kind;
  namespace t = dds::topic;
  auto w1 = p->create_writer<dds::wheel_input>(to_peer(t::wheel_input), q::data);
  auto w2 = p->create_writer<dds::floor_motion>(to_peer(t::floor_motion), q::data);
  auto w3 = p->create_writer<dds::seat_force>(to_peer(t::seat_force), q::data);
  auto w4 = p->create_writer<dds::body_response>(to_peer(t::body_response), q::data);
  auto w5 = p->create_writer<dds::metric>(to_peer(t::metric), q::control);
  auto w6 = p->create_writer<dds::step_grant>(to_peer(t::step_grant), q::control);
  auto w7 = p->create_writer<dds::step_report>(to_peer(t::step_report), q::control);
  auto w8 = p->create_writer<dds::announcement>(to_peer(t::announcement), q::state);
  auto w9 = p->create_writer<dds::scenario_assignment>(to_peer(t::scenario_assignment), q::state);
  auto r1 = p->create_reader<dds::wheel_input>(from_peer(t::wheel_input), q::data);
  auto r2 = p->create_reader<dds::floor_motion>(from_peer(t::floor_motion), q::data);
  auto r3 = p->create_reader<dds::seat_force>(from_peer(t::seat_force), q::data);
  auto r4 = p->create_reader<dds::body_response>(from_peer(t::body_response), q::data);
  auto r5 = p->create_reader<dds::metric>(from_peer(t::metric), q::control);
  auto r6 = p->create_reader<dds::step_grant>(from_peer(t::step_grant), q::control);
  auto r7 = p->create_reader<dds::step_report>(from_peer(t::step_report), q::control);
  auto r8 = p->create_reader<dds::announcement>(from_peer(t::announcement), q::state);
  auto r9 = p->create_reader<dds::scenario_assignment>(from_peer(t::scenario_assignment), q::state);
  auto all_matched = [&] {
    return w1.matched() && w2.matched() && w3.matched() && w4.matched() && w5.matched() &&
           w6.matched() && w7.matched() && w8.matched() && w9.matched() && r1.matched() &&
           r2.matched() && r3.matched() && r4.matched() && r5.matched() && r6.matched() &&
           r7.matched() && r8.matched() && r9.matched();
  };
  ASSERT_TRUE(p->wait_until(all_matched, 15s))
      << "peer of vendor " << dds::to_string(remote) << " did not match every endpoint";

  // Values chosen to expose truncation, byte order and field-order mistakes.
  dds::wheel_input s1{"run-α", 123456789012LL, -987654321098765LL, {}, {}};
  for (int i = 0; i < 300; ++i) {
    s1.elevation_m.push_back(std::ldexp(1.0 + i, -i % 40) * (i % 2 ? -1 : 1));
    s1.elevation_rate_mps.push_back(1e-300 * i);
  }
  // Seat batches: strings of several lengths (alignment after each), an empty string, and the
  // seat-major point matrix.
  dds::floor_motion s2{"r",
                       42,
                       42'000'000,
                       "sensor:/data/rig 3/floor.csv",
                       false,
                       {"seat_07", "", "row10_right_window"},
                       {0.0125, -0.0, 1e-310},
                       {-0.5, 2.5, -3.75},
                       {9.81e3, -1e300, 0.1},
                       {0.5, -0.25, 7e-3},
                       {-1.5, 0.0, 3.5e-7}};
  dds::seat_force s3{"r", -1, -1, {"seat_29", "driver"}, {-1234.5, 0.25}};
  dds::body_response s4{"r",
                        7,
                        7'000'000,
                        "occupant:boileau-rakheja",
                        {"seat", "pelvis", "upper_torso", "head"},
                        {"driver", "row3"},
                        {1.5, -2.5, 3.25, -4.125, 5.0, 6.0, -7.0, 8.5},
                        {612.0, -1.0},
                        {0.125, -0.25, 9.75, 0.5, -1.5, -9.5}};
  dds::metric s5{"r", "iso-c-60kmh", "seat_07", "head", "a_w", 0.4321, "m/s^2"};
  dds::step_grant s6{"r", 9'000'000'000LL};
  dds::step_report s7{"occupant-3", "r", 77, 1, "CVODE failed: \"tolerance\"\n"};
  dds::announcement s8{"vehicle", "r", "vehicle", "fast", 4194304, "ready"};
  dds::scenario_assignment s9{"r", "farm-17", std::string(200'000, 'x') + "end", 1'000'000, 60'000};
  {
    dds::wheel_input p1;
    dds::floor_motion p2;
    dds::seat_force p3;
    dds::body_response p4;
    dds::metric p5;
    dds::step_grant p6;
    dds::step_report p7;
    dds::announcement p8;
    dds::scenario_assignment p9;
    p1.run = p2.run = p3.run = p4.run = p5.run = p6.run = p7.run = p8.run = p9.run = probe_run;
    p7.component = p8.component = "probe";
    bool b1 = false, b2 = false, b3 = false, b4 = false, b5 = false, b6 = false, b7 = false,
         b8 = false, b9 = false;
    auto synced = [&] {
      auto echo_seen = [](auto& r, auto sample, bool& seen) {
        while (r.take_one(sample)) seen = seen || is_probe(sample);
      };
      echo_seen(r1, p1, b1), echo_seen(r2, p2, b2), echo_seen(r3, p3, b3), echo_seen(r4, p4, b4);
      echo_seen(r5, p5, b5), echo_seen(r6, p6, b6), echo_seen(r7, p7, b7), echo_seen(r8, p8, b8);
      echo_seen(r9, p9, b9);
      return b1 && b2 && b3 && b4 && b5 && b6 && b7 && b8 && b9;
    };
    const auto end = std::chrono::steady_clock::now() + 15s;
    while (!synced() && std::chrono::steady_clock::now() < end) {
      w1.write(p1), w2.write(p2), w3.write(p3), w4.write(p4), w5.write(p5), w6.write(p6);
      w7.write(p7), w8.write(p8), w9.write(p9);
      p->wait_until(synced, 200ms);
    }
    ASSERT_TRUE(synced()) << "probes never came back";
  }
  w1.write(s1), w2.write(s2), w3.write(s3), w4.write(s4), w5.write(s5);
  w6.write(s6), w7.write(s7), w8.write(s8), w9.write(s9);

  std::vector<dds::wheel_input> g1;
  std::vector<dds::floor_motion> g2;
  std::vector<dds::seat_force> g3;
  std::vector<dds::body_response> g4;
  std::vector<dds::metric> g5;
  std::vector<dds::step_grant> g6;
  std::vector<dds::step_report> g7;
  std::vector<dds::announcement> g8;
  std::vector<dds::scenario_assignment> g9;
  auto all_back = [&] {
    r1.take(g1), r2.take(g2), r3.take(g3), r4.take(g4), r5.take(g5), r6.take(g6), r7.take(g7),
        r8.take(g8), r9.take(g9);
    drop_probes(g1), drop_probes(g2), drop_probes(g3), drop_probes(g4), drop_probes(g5);
    drop_probes(g6), drop_probes(g7), drop_probes(g8), drop_probes(g9);
    return !g1.empty() && !g2.empty() && !g3.empty() && !g4.empty() && !g5.empty() && !g6.empty() &&
           !g7.empty() && !g8.empty() && !g9.empty();
  };
  ASSERT_TRUE(p->wait_until(all_back, 15s))
      << "echo missing: " << g1.size() << g2.size() << g3.size() << g4.size() << g5.size()
      << g6.size() << g7.size() << g8.size() << g9.size();
  EXPECT_EQ(g1.front(), s1);
  EXPECT_EQ(g2.front(), s2);
  EXPECT_EQ(g3.front(), s3);
  EXPECT_EQ(g4.front(), s4);
  EXPECT_EQ(g5.front(), s5);
  EXPECT_EQ(g6.front(), s6);
  EXPECT_EQ(g7.front(), s7);
  EXPECT_EQ(g8.front(), s8);
  EXPECT_EQ(g9.front(), s9);
  EXPECT_EQ(g1.size() + g2.size() + g3.size() + g4.size() + g5.size() + g6.size() + g7.size() +
                g8.size() + g9.size(),
            9u);
}

INSTANTIATE_TEST_SUITE_P(vendors, dds_exchange,
                         ::testing::Values(vendor_pair{dds::vendor::fast, dds::vendor::cyclone},
                                           vendor_pair{dds::vendor::cyclone, dds::vendor::fast},
                                           vendor_pair{dds::vendor::fast, dds::vendor::fast},
                                           vendor_pair{dds::vendor::cyclone, dds::vendor::cyclone}),
                         [](const auto& info) {
                           return std::string(dds::to_string(info.param.local)) + "_to_" +
                                  dds::to_string(info.param.peer);
                         });

// ---------------------------------------------------------------------------------------------
// participant::writers_in_sync: a Fast DDS writer whose samples a Cyclone reader could still lose
// for good (it has not acknowledged them, so it saw no heartbeat yet) is not in sync until that
// reader acknowledges; a stopped peer cannot, a continued one does. Without a Cyclone peer, and
// for a Cyclone writer, there is nothing to wait for.
TEST(dds_sync, a_writer_is_in_sync_once_a_cyclone_reader_acknowledged_what_it_wrote) {
  struct case_t {
    dds::vendor local, peer;
    bool waits;  // for the peer's acknowledgement
  };
  for (const auto& c : {case_t{dds::vendor::fast, dds::vendor::cyclone, true},
                        case_t{dds::vendor::fast, dds::vendor::fast, false},
                        case_t{dds::vendor::cyclone, dds::vendor::fast, false}}) {
    const std::string label =
        std::string(dds::to_string(c.local)) + " -> " + dds::to_string(c.peer);
    const int domain = test_domain(40 + static_cast<int>(c.local) * 2 + static_cast<int>(c.peer));
    child peer(peer_args(c.peer, domain, "sync-peer"));
    ASSERT_GT(peer.pid(), 0);
    auto p = dds::make_participant(c.local, domain, "sync-test");
    auto w =
        p->create_writer<dds::step_grant>(to_peer(dds::topic::step_grant), dds::qos_kind::control);
    auto r = p->create_reader<dds::step_grant>(from_peer(dds::topic::step_grant),
                                               dds::qos_kind::control);
    ASSERT_TRUE(p->wait_until([&] { return w.matched() && r.matched(); }, 15s)) << label;
    EXPECT_TRUE(p->writers_in_sync()) << label << ": nothing written yet";

    ASSERT_EQ(::kill(peer.pid(), SIGSTOP), 0);
    w.write(dds::step_grant{probe_run, 1});
    // Several of the writer's 50 ms heartbeats go unanswered; well within the 1 s lease.
    std::this_thread::sleep_for(300ms);
    const bool before_ack = p->writers_in_sync();
    ASSERT_EQ(::kill(peer.pid(), SIGCONT), 0);
    EXPECT_EQ(before_ack, !c.waits) << label;
    // Acknowledgements wake no one: look every 10 ms.
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!p->writers_in_sync() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(10ms);
    EXPECT_TRUE(p->writers_in_sync()) << label;
    EXPECT_TRUE(w.wait_for_acks(5s)) << label;
  }
}

// ---------------------------------------------------------------------------------------------
// Two runs on one host: a participant on domain A gets the echo of its own peer on A, while a
// participant on domain B, served by a peer on B, never sees A's samples nor A's participants.
TEST(dds_isolation, two_domains_do_not_see_each_other) {
  const int da = test_domain(20), db = test_domain(21);
  ASSERT_NE(da, db);
  child peer_a(peer_args(dds::vendor::cyclone, da, "peer-domain-a"));
  child peer_b(peer_args(dds::vendor::fast, db, "peer-domain-b"));
  auto pa = dds::make_participant(dds::vendor::fast, da, "test-domain-a");
  auto pb = dds::make_participant(dds::vendor::cyclone, db, "test-domain-b");
  const std::string out = to_peer(dds::topic::step_grant), in = from_peer(dds::topic::step_grant);
  auto wa = pa->create_writer<dds::step_grant>(out, dds::qos_kind::control);
  auto ra = pa->create_reader<dds::step_grant>(in, dds::qos_kind::control);
  auto rb = pb->create_reader<dds::step_grant>(in, dds::qos_kind::control);
  auto wb = pb->create_writer<dds::step_grant>(out, dds::qos_kind::control);
  ASSERT_TRUE(pa->wait_until([&] { return wa.matched() >= 1 && ra.matched() >= 1; }, 15s));
  ASSERT_TRUE(pb->wait_until([&] { return wb.matched() >= 1 && rb.matched() >= 1; }, 15s));
  std::vector<dds::step_grant> got_a, got_b;
  {  // sync domain A's topic first (see probe_run)
    bool back = false;
    auto synced = [&] {
      dds::step_grant g;
      while (ra.take_one(g)) back = back || is_probe(g);
      return back;
    };
    const auto end = std::chrono::steady_clock::now() + 15s;
    while (!synced() && std::chrono::steady_clock::now() < end) {
      wa.write({probe_run, -1});
      pa->wait_until(synced, 200ms);
    }
    ASSERT_TRUE(back) << "probe never came back on domain " << da;
  }
  for (int k = 0; k < 20; ++k) wa.write({"run-a", k});
  ASSERT_TRUE(
      pa->wait_until([&] { return ra.take(got_a), drop_probes(got_a), got_a.size() >= 20; }, 10s));
  // B's peer would have echoed anything that leaked into domain B well within this time.
  pb->wait_until([&] { return rb.take(got_b), !got_b.empty(); }, 1500ms);
  EXPECT_TRUE(got_b.empty()) << got_b.size() << " samples of domain " << da << " seen on " << db;
  EXPECT_EQ(wa.matched(), 1);
  EXPECT_EQ(rb.matched(), 1);
  for (auto* p : {pa.get(), pb.get()})
    for (const auto& e : p->take_peer_events())
      EXPECT_TRUE(e.name.rfind(p == pa.get() ? "peer-domain-b" : "peer-domain-a", 0) != 0 &&
                  e.name != (p == pa.get() ? "test-domain-b" : "test-domain-a"))
          << p->name() << " saw " << e.name;
}

// ---------------------------------------------------------------------------------------------
// Death of a component: after SIGKILL of the peer process, its participant lease (1 s) expires
// and the loss is reported within 2 s (docs/dds.md#leases).
class dds_lease : public ::testing::TestWithParam<vendor_pair> {};

TEST_P(dds_lease, sigkill_of_peer_is_noticed_within_two_seconds) {
  const auto [local, remote] = GetParam();
  const int domain = test_domain(30 + static_cast<int>(local) * 2 + static_cast<int>(remote));
  child peer(peer_args(remote, domain, "doomed-peer"));
  auto p = dds::make_participant(local, domain, "lease-test");
  std::string guid;
  auto discovered = [&] {
    for (const auto& e : p->take_peer_events())
      if (e.kind == dds::peer_event_kind::discovered && e.name == "doomed-peer") guid = e.guid;
    return !guid.empty();
  };
  ASSERT_TRUE(p->wait_until(discovered, 15s)) << "peer never discovered";
  // Let discovery settle so the lease is the only thing that can report the loss.
  p->wait_until([] { return false; }, 500ms);
  const auto t_kill = std::chrono::steady_clock::now();
  peer.kill_now();
  bool lost = false;
  auto lost_event = [&] {
    for (const auto& e : p->take_peer_events())
      if (e.kind == dds::peer_event_kind::lost && e.guid == guid) lost = true;
    return lost;
  };
  p->wait_until(lost_event, 5s);
  const double dt =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_kill).count();
  ASSERT_TRUE(lost) << "loss never reported";
  EXPECT_LT(dt, 2.0) << "loss reported after " << dt << " s";
  EXPECT_GT(dt, 0.5) << "reported before a 1 s lease could expire: not the lease";
  std::printf("[ lease ] %s sees %s die after %.3f s\n", dds::to_string(local),
              dds::to_string(remote), dt);
}

INSTANTIATE_TEST_SUITE_P(vendors, dds_lease,
                         ::testing::Values(vendor_pair{dds::vendor::fast, dds::vendor::cyclone},
                                           vendor_pair{dds::vendor::cyclone, dds::vendor::fast},
                                           vendor_pair{dds::vendor::fast, dds::vendor::fast},
                                           vendor_pair{dds::vendor::cyclone, dds::vendor::cyclone}),
                         [](const auto& info) {
                           return std::string(dds::to_string(info.param.local)) + "_watches_" +
                                  dds::to_string(info.param.peer);
                         });

// ---------------------------------------------------------------------------------------------
// Kept endpoints (participant::keep_endpoints, issue 32): a reader and writer made again after
// their handles went are the same endpoints, still matched with the peer (no endpoint made, no
// match changed, nothing to discover: matched at once); what the first reader left unread is not
// handed to the second; samples written through the kept writer still reach the peer and come
// back. Without keeping, the same calls make new endpoints.
class dds_kept : public ::testing::TestWithParam<vendor_pair> {};

TEST_P(dds_kept, endpoints_made_again_are_the_kept_ones_still_matched) {
  const auto [local, remote] = GetParam();
  const int domain = test_domain(50 + static_cast<int>(local) * 2 + static_cast<int>(remote));
  child peer(peer_args(remote, domain, "kept-peer"));
  ASSERT_GT(peer.pid(), 0);
  auto p = dds::make_participant(local, domain, "kept-test");
  p->keep_endpoints();
  const auto to = to_peer(dds::topic::step_grant), from = from_peer(dds::topic::step_grant);
  const auto echo = [&](dds::writer<dds::step_grant>& w, dds::reader<dds::step_grant>& r,
                        const std::string& run) {
    std::vector<dds::step_grant> got;
    const auto deadline = std::chrono::steady_clock::now() + 15s;
    while (std::chrono::steady_clock::now() < deadline) {
      w.write(dds::step_grant{run, 7});  // again until it comes back: the first may be lost
      p->wait_until([&] { return r.take(got), !got.empty(); }, 200ms);
      drop_probes(got);
      std::erase_if(got, [&](const auto& g) { return g.run != run; });
      if (!got.empty()) return got.front();
    }
    return dds::step_grant{};
  };
  std::uint64_t matches = 0;
  {
    auto w = p->create_writer<dds::step_grant>(to, dds::qos_kind::control);
    auto r = p->create_reader<dds::step_grant>(from, dds::qos_kind::control);
    EXPECT_EQ(p->endpoints_created(), 2u);
    ASSERT_TRUE(p->wait_until([&] { return w.matched() >= 1 && r.matched() >= 1; }, 15s));
    EXPECT_EQ(echo(w, r, "run-1"), (dds::step_grant{"run-1", 7}));
    // One more echo of run 1 left unread in the reader when its handle goes.
    w.write(dds::step_grant{"run-1", 8});
    ASSERT_TRUE(p->wait_for_data(5s).data);
    // Let the matches of the peer's side settle: none may change from here on.
    p->wait_until([] { return false; }, 300ms);
    matches = p->match_changes();
    p->take_peer_events();
  }
  auto w = p->create_writer<dds::step_grant>(to, dds::qos_kind::control);
  auto r = p->create_reader<dds::step_grant>(from, dds::qos_kind::control);
  EXPECT_EQ(p->endpoints_created(), 2u) << "made new endpoints instead of taking the kept ones";
  EXPECT_GE(w.matched(), 1) << "the kept writer is not matched at once";
  EXPECT_GE(r.matched(), 1) << "the kept reader is not matched at once";
  dds::step_grant left;
  EXPECT_FALSE(r.take_one(left)) << "the last handle's sample " << left.run << "/"
                                 << left.up_to_step << " reached the new one";
  EXPECT_EQ(echo(w, r, "run-2"), (dds::step_grant{"run-2", 7}));
  // Unless the peer's participant itself was lost meanwhile (its lease ran out on a loaded
  // machine, and discovery matched its endpoints anew): that is a change a warm start must see.
  const auto events = p->take_peer_events();
  const bool peer_lost = std::any_of(events.begin(), events.end(), [](const auto& e) {
    return e.kind == dds::peer_event_kind::lost;
  });
  if (!peer_lost) {
    EXPECT_EQ(p->match_changes(), matches) << "a kept endpoint was matched again";
  }

  // The same on a participant that does not keep its endpoints: each handle is a new endpoint.
  auto q = dds::make_participant(local, domain, "unkept-test");
  { auto once = q->create_reader<dds::step_grant>(from, dds::qos_kind::control); }
  auto again = q->create_reader<dds::step_grant>(from, dds::qos_kind::control);
  EXPECT_EQ(q->endpoints_created(), 2u);
}

INSTANTIATE_TEST_SUITE_P(vendors, dds_kept,
                         ::testing::Values(vendor_pair{dds::vendor::fast, dds::vendor::cyclone},
                                           vendor_pair{dds::vendor::cyclone, dds::vendor::fast},
                                           vendor_pair{dds::vendor::fast, dds::vendor::fast},
                                           vendor_pair{dds::vendor::cyclone, dds::vendor::cyclone}),
                         [](const auto& info) {
                           return std::string(dds::to_string(info.param.local)) + "_with_" +
                                  dds::to_string(info.param.peer);
                         });
