// A run whose components sit on different hosts (issue 11), on hosts made of network namespaces
// this test creates: three "hosts" (orchestrator + road, vehicle, occupant + evaluator), each
// with lo and one veth to a bridge in a fourth namespace, addresses 10.214.0.1-3/24 that exist
// only inside them and no route anywhere else. Every busride process runs inside its host's
// namespace (`ip netns exec`) with `--network netns-lab` (configs/networks/), started by hand as
// an operator would on real hosts: `busride component KIND ... --network P` per host and
// `busride run --connect ... --network P` on the orchestrator's host.
//
// Asserted: each vendor pairing gives the in-process run's time series (`busride simulate`) and
// its metrics; packets crossed every veth; not one packet of the run left on an interface of the
// machine itself (a packet socket in the test's own network namespace sees every frame sent
// there: none may carry a 10.214.0.0/16 address or the run's RTPS / Discovery Server ports, and
// a deliberate datagram on lo proves the capture sees them); no socket of the run is bound off
// its host's address (or loopback), no multicast group is joined. A killed remote component and a
// lost link (its veth set down) stop the run with a named error within the lease.
//
// Needs root (ip netns). Without it every test here is skipped, saying why; CI runs as root.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <netinet/ip.h>
#include <netinet/udp.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <mutex>
#include <regex>
#include <set>

#include "netns_lab.hpp"
#include "skip_or_fail.hpp"
#include "test_run_helpers.hpp"

namespace busride::test {
namespace {

using namespace std::chrono_literals;

const int domain = 7;  // the lab's namespaces are private, so no other run can share it

// Counts frames sent on the interfaces of the test's own network namespace (the machine's, not
// the lab's): every frame on anything but lo that carries a lab address or one of the run's
// ports is a breach; frames on lo with the run's ports only show that the capture works.
class own_interfaces_watch {
 public:
  own_interfaces_watch() {
    fd_ = ::socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    lo_ = static_cast<int>(::if_nametoindex("lo"));
    if (fd_ >= 0) thread_ = std::thread([this] { loop(); });
  }
  ~own_interfaces_watch() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  long breaches() const { return breaches_; }
  long seen_on_lo() const { return on_lo_; }
  // Frames the kernel could not queue for the capture (a very busy machine): printed, since the
  // capture cannot vouch for them.
  unsigned dropped() const {
    tpacket_stats st{};
    socklen_t len = sizeof st;
    if (fd_ < 0 || ::getsockopt(fd_, SOL_PACKET, PACKET_STATISTICS, &st, &len) != 0) return 0;
    return dropped_ += st.tp_drops;  // reading resets the kernel's counter
  }
  std::string first_breach() const {
    std::lock_guard lock(m_);
    return first_;
  }
  static bool run_port(int port) {
    const int base = 7400 + 250 * domain;
    return (port >= base && port < base + 250) || port == 11811 + domain;
  }

 private:
  void loop() {
    unsigned char buf[65536];
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      sockaddr_ll from{};
      socklen_t len = sizeof from;
      const ssize_t n =
          ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
      if (n <= 0 || from.sll_pkttype != PACKET_OUTGOING) continue;
      if (ntohs(from.sll_protocol) != ETH_P_IP) continue;
      // lo frames carry an all-zero Ethernet header too: the IP header follows 14 bytes in.
      const std::size_t off = 14;
      if (static_cast<std::size_t>(n) < off + sizeof(iphdr)) continue;
      iphdr ip;
      std::memcpy(&ip, buf + off, sizeof ip);
      const std::uint32_t src = ntohl(ip.saddr), dst = ntohl(ip.daddr);
      const bool lab_address = (src >> 16) == 0x0AD6 || (dst >> 16) == 0x0AD6;  // 10.214/16
      bool port = false;
      if (ip.protocol == IPPROTO_UDP &&
          static_cast<std::size_t>(n) >= off + ip.ihl * 4u + sizeof(udphdr)) {
        udphdr u;
        std::memcpy(&u, buf + off + ip.ihl * 4u, sizeof u);
        port = run_port(ntohs(u.dest)) || run_port(ntohs(u.source));
      }
      if (from.sll_ifindex == lo_) {
        if (port) ++on_lo_;
        continue;
      }
      if (!lab_address && !port) continue;
      ++breaches_;
      std::lock_guard lock(m_);
      if (first_.empty()) {
        char ifname[IF_NAMESIZE] = {};
        ::if_indextoname(static_cast<unsigned>(from.sll_ifindex), ifname);
        in_addr s{ip.saddr}, d{ip.daddr};
        first_ = std::string(ifname) + ": " + ::inet_ntoa(s);
        first_ += std::string(" -> ") + ::inet_ntoa(d);
      }
    }
  }
  int fd_ = -1, lo_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<long> breaches_{0}, on_lo_{0};
  mutable unsigned dropped_ = 0;
  mutable std::mutex m_;
  std::string first_;
  std::thread thread_;
};

// Processes started inside the lab; each one still running is killed and reaped on the way out.
struct lab_processes {
  std::map<std::string, child> by_name;
  child start_in(const std::string& ns, const std::string& name,
                 const std::vector<std::string>& args, const std::filesystem::path& log) {
    use_loopback_profiles();
    std::vector<std::string> argv{"ip", "netns", "exec", ns, busride_exe};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> c;
    for (auto& a : argv) c.push_back(a.data());
    c.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
      // Generated DDS profiles of a process that gets killed stay in the test's scratch folder.
      ::setenv("TMPDIR", log.parent_path().c_str(), 1);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::execvp("ip", c.data());  // ip execs busride in the namespace: the pid stays busride's
      ::_exit(127);
    }
    return by_name[name] = child{pid, log};
  }
  ~lab_processes() {
    for (auto& [name, ch] : by_name) {
      if (ch.pid <= 0) continue;
      ::kill(ch.pid, SIGKILL);
      int st = 0;
      ::waitpid(ch.pid, &st, 0);
    }
  }
  int wait(const std::string& name, std::chrono::milliseconds timeout) {
    auto& ch = by_name.at(name);
    const int rc = wait_for(ch, timeout);
    ch.pid = -1;
    return rc;
  }
};

struct sock_line {
  std::string local_ip, line;
};
std::vector<sock_line> sockets_in(const std::string& ns) {
  std::vector<sock_line> out;
  const std::regex re(R"(^\S+\s+\S+\s+\d+\s+\d+\s+(\S+):(\d+|\*)\s+.*$)");
  std::istringstream in(capture("ip netns exec " + ns + " ss -uatnH"));
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_match(line, m, re)) out.push_back({m[1], line});
  }
  return out;
}

std::vector<std::string> scenario() {
  return {
      "--seats", "front_passenger,row3", "--speed-kmh", "40", "--duration-s", "1.5", "--rate-hz",
      "1000"};
}

std::vector<std::string> with_out(std::vector<std::string> a, const std::string& out) {
  auto s = scenario();
  a.insert(a.end(), s.begin(), s.end());
  a.insert(a.end(), {"--out", out});
  return a;
}

// Where each component runs: host index into lab::ns.
const std::vector<std::pair<std::string, std::size_t>> placement = {
    {"road", 0}, {"vehicle", 1}, {"occupant", 2}, {"evaluator", 2}};

struct lab_run {
  std::map<std::string, std::string> vendor;  // kind (and "orchestrator") → fast | cyclone
  std::string network = "netns-lab";
  int discovery_server_host = -1;  // >= 0: start `busride discovery-server` on that host first
  double duration_s = 1.5;
};

double max_relative_difference(const csv_table& got, const csv_table& ref, std::size_t& compared) {
  compared = 0;
  if (got.header != ref.header || got.rows.size() != ref.rows.size()) return INFINITY;
  double worst = 0;
  for (std::size_t j = 0; j < ref.header.size(); ++j) {
    double ss = 0;
    for (const auto& r : ref.rows) ss += r[j] * r[j];
    const double scale = std::max(std::sqrt(ss / ref.rows.size()), 1e-300);
    for (std::size_t i = 0; i < ref.rows.size(); ++i, ++compared)
      worst = std::max(worst, std::abs(got.rows[i][j] - ref.rows[i][j]) / scale);
  }
  return worst;
}

void expect_lab_run_matches_in_process(const lab_run& r, const std::string& name) {
  BUSRIDE_SKIP_OR_FAIL_IF(cannot_build_lab());
  const auto dir = fresh_dir(name);
  std::string log;
  ASSERT_EQ(run(with_out({"simulate"}, (dir / "simulate.csv").string()), dir, log), 0) << log;
  const auto ref = read_numeric_csv(dir / "simulate.csv");

  own_interfaces_watch watch;
  ASSERT_TRUE(watch.ok()) << "cannot open a packet socket: " << std::strerror(errno);
  lab net;
  ASSERT_TRUE(net.ok) << "could not build the lab: " << net.failed;
  std::vector<long> tx_before;
  for (std::size_t h = 0; h < 3; ++h) tx_before.push_back(net.tx_packets(h));

  lab_processes procs;
  const std::string run_id = name + "-" + net.tag;
  const std::string d = std::to_string(domain);
  if (r.discovery_server_host >= 0)
    procs.start_in(net.ns[static_cast<std::size_t>(r.discovery_server_host)], "discovery-server",
                   {"discovery-server", "--network", r.network, "--domain", d},
                   dir / "discovery-server.log");
  for (const auto& [kind, host] : placement)
    procs.start_in(net.ns[host], kind,
                   {"component", kind, "--run", run_id, "--domain", d, "--dds", r.vendor.at(kind),
                    "--network", r.network},
                   dir / (kind + ".log"));
  auto args = scenario();
  args.insert(args.begin(), {"run", "--connect", "--run-id", run_id, "--domain", d, "--dds",
                             r.vendor.at("orchestrator"), "--network", r.network, "--timeseries",
                             "--out", dir.string()});
  procs.start_in(net.ns[0], "orchestrator", args, dir / "log.txt");
  const int rc = procs.wait("orchestrator", 90s);
  ASSERT_EQ(rc, 0) << slurp(dir / "log.txt") << "\n-- vehicle:\n" << slurp(dir / "vehicle.log");
  for (const auto& [kind, host] : placement)
    EXPECT_EQ(procs.wait(kind, 10s), 0) << kind << ": " << slurp(dir / (kind + ".log"));
  const std::string igmp_a = capture("ip netns exec " + net.ns[0] + " cat /proc/net/igmp");
  if (r.network == "netns-lab-ds") {  // started by the orchestrator, on its host
    EXPECT_NE(slurp(dir / "log.txt")
                  .find("Discovery Server of run " + run_id +
                        " on 10.214.0.1:" + std::to_string(11811 + domain)),
              std::string::npos)
        << slurp(dir / "log.txt");
  }
  if (r.discovery_server_host >= 0) {
    ::kill(procs.by_name.at("discovery-server").pid, SIGTERM);
    EXPECT_EQ(procs.wait("discovery-server", 10s), 0) << "discovery-server did not stop cleanly";
    EXPECT_NE(slurp(dir / "discovery-server.log")
                  .find("on " + std::string(host_address[r.discovery_server_host]) + ":" +
                        std::to_string(11811 + domain)),
              std::string::npos)
        << slurp(dir / "discovery-server.log");
  }

  std::size_t compared = 0;
  const auto got = read_numeric_csv(dir / "timeseries.csv");
  EXPECT_EQ(got.header, ref.header);
  EXPECT_EQ(got.rows.size(), ref.rows.size());
  const double diff = max_relative_difference(got, ref, compared);
  std::cout << "[ " << name << " ] " << compared << " values, max relative difference " << diff
            << "\n";
  EXPECT_LE(diff, 1e-9);
  EXPECT_GT(compared, 1000u);
  std::stringstream metrics(slurp(dir / "metrics.csv"));
  int rows = -1;
  for (std::string line; std::getline(metrics, line);) ++rows;
  // + each seat's floor and seat surface (4 SEAT and travel, 6 ISO 2631-5 figures)
  EXPECT_EQ(rows, 2 * 4 * 5 + 2 * 5 + 2 * (4 + 6)) << "metrics.csv rows";

  // Traffic crossed the veths: every host sent on its link.
  for (std::size_t h = 0; h < 3; ++h) {
    const long sent = net.tx_packets(h) - tx_before[h];
    std::cout << "[ " << name << " ] " << net.dev[h] << " (" << host_address[h] << ") sent " << sent
              << " packets\n";
    EXPECT_GT(sent, 100) << "host " << net.ns[h] << " hardly used its link";
  }
  EXPECT_EQ(igmp_a.find("0100FFEF"), std::string::npos) << igmp_a;  // 239.255.0.1 not joined

  // Nothing on the machine's own interfaces, and the capture does see the run's ports on lo.
  EXPECT_EQ(watch.breaches(), 0) << "sent on an interface of the machine: " << watch.first_breach();
  std::cout << "[ " << name << " ] machine's own interfaces: " << watch.breaches()
            << " frames of the run (capture dropped " << watch.dropped() << " frames)\n";
  sh("bash -c 'echo x > /dev/udp/127.0.0.1/" + std::to_string(11811 + domain) + "'");
  const auto until = std::chrono::steady_clock::now() + 2s;
  while (watch.seen_on_lo() == 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(10ms);
  EXPECT_GT(watch.seen_on_lo(), 0) << "the capture did not see a deliberate datagram on lo";
}

std::map<std::string, std::string> all(const std::string& v) {
  return {{"orchestrator", v}, {"road", v}, {"vehicle", v}, {"occupant", v}, {"evaluator", v}};
}

TEST(RunNetwork, FastAcrossThreeHostsEqualsInProcess) {
  expect_lab_run_matches_in_process({all("fast")}, "net-fast");
}
TEST(RunNetwork, CycloneAcrossThreeHostsEqualsInProcess) {
  expect_lab_run_matches_in_process({all("cyclone")}, "net-cyclone");
}
TEST(RunNetwork, MixedVendorsAcrossThreeHostsEqualInProcess) {
  // Every host talks to both vendors: Fast DDS road and evaluator, Cyclone vehicle, occupant and
  // orchestrator, found through the peer lists of both.
  expect_lab_run_matches_in_process({{{"orchestrator", "cyclone"},
                                      {"road", "fast"},
                                      {"vehicle", "cyclone"},
                                      {"occupant", "cyclone"},
                                      {"evaluator", "fast"}}},
                                    "net-mixed");
}
TEST(RunNetwork, FastThroughTheOrchestratorsDiscoveryServerEqualsInProcess) {
  lab_run r{all("fast")};
  r.network = "netns-lab-ds";  // the orchestrator's host runs the server: `busride run` starts it
  expect_lab_run_matches_in_process(r, "net-fast-ds");
}

}  // namespace
}  // namespace busride::test

namespace busride::test {
namespace {

TEST(RunNetwork, FastThroughAStandaloneDiscoveryServerEqualsInProcess) {
  // `busride discovery-server` on the vehicle's host, named by a profile FILE of the test's own.
  const auto file = fresh_dir("net-ds-file") / "lab-ds-on-vehicle.textproto";
  std::ofstream(file) << "hosts { name: \"a\" address: \"10.214.0.1\" }\n"
                         "hosts { name: \"b\" address: \"10.214.0.2\" }\n"
                         "hosts { name: \"c\" address: \"10.214.0.3\" }\n"
                         "participants_per_host: 8\n"
                         "fast_discovery_server { host: \"b\" }\n";
  lab_run r{all("fast")};
  r.network = file.string();
  r.discovery_server_host = 1;
  expect_lab_run_matches_in_process(r, "net-fast-ds-standalone");
}

// A remote component dies (SIGKILL) or its host's link goes down mid-run: the orchestrator stops
// the run, naming the component and its lost lease, and the others are told to abort.
void lose_vehicle(const std::string& vendor, bool link_down, const std::string& name,
                  const std::string& network = "netns-lab") {
  BUSRIDE_SKIP_OR_FAIL_IF(cannot_build_lab());
  const auto dir = fresh_dir(name);
  own_interfaces_watch watch;
  ASSERT_TRUE(watch.ok());
  lab net;
  ASSERT_TRUE(net.ok) << "could not build the lab: " << net.failed;
  lab_processes procs;
  const std::string run_id = name + "-" + net.tag;
  const std::string d = std::to_string(domain);
  for (const auto& [kind, host] : placement)
    procs.start_in(
        net.ns[host], kind,
        {"component", kind, "--run", run_id, "--domain", d, "--dds", vendor, "--network", network},
        dir / (kind + ".log"));
  procs.start_in(
      net.ns[0], "orchestrator",
      {"run", "--connect", "--run-id", run_id, "--domain", d, "--dds", vendor, "--network", network,
       "--seats", "front_passenger,row3", "--duration-s", "60", "--out", dir.string()},
      dir / "log.txt");
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (slurp(dir / "log.txt").find("components ready") == std::string::npos) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << slurp(dir / "log.txt");
    std::this_thread::sleep_for(10ms);
  }
  std::this_thread::sleep_for(300ms);  // well into the run

  // Mid-run, every socket of the run is on its host's lab address (or loopback): the wildcard
  // binds went to the profile's address, not to every interface.
  for (std::size_t h = 0; h < 3; ++h) {
    const auto socks = sockets_in(net.ns[h]);
    EXPECT_GE(socks.size(), 2u) << "no DDS sockets seen on " << net.ns[h];
    for (const auto& s : socks)
      EXPECT_TRUE(s.local_ip == host_address[h] || s.local_ip.rfind("127.", 0) == 0)
          << net.ns[h] << ": " << s.line;
  }

  const auto lost_at = std::chrono::steady_clock::now();
  if (link_down)
    ASSERT_EQ(sh("ip -n " + net.ns[1] + " link set " + net.dev[1] + " down"), 0);
  else
    ::kill(procs.by_name.at("vehicle").pid, SIGKILL);
  const int rc = procs.wait("orchestrator", 10s);
  const double stop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - lost_at).count();
  const auto log = slurp(dir / "log.txt");
  std::cout << "[ " << name << " ] stopped in " << stop_s << " s: "
            << log.substr(log.rfind("error") == std::string::npos ? 0 : log.rfind("error"), 200)
            << "\n";
  EXPECT_EQ(rc, 1) << log;
  EXPECT_LT(stop_s, 2.0);  // lease 1 s plus the vendor's check period, as on loopback
  EXPECT_NE(log.find("'vehicle' after step"), std::string::npos) << log;
  EXPECT_NE(log.find("lease"), std::string::npos) << log;
  for (const char* kind : {"road", "occupant", "evaluator"})
    EXPECT_EQ(procs.wait(kind, 10s), 1)
        << kind << ": " << slurp(dir / (std::string(kind) + ".log"));
  if (link_down) {  // cut off, the vehicle loses the orchestrator's lease in turn
    EXPECT_EQ(procs.wait("vehicle", 10s), 1) << slurp(dir / "vehicle.log");
  }
  EXPECT_EQ(watch.breaches(), 0) << "sent on an interface of the machine: " << watch.first_breach();
}

TEST(RunNetwork, KilledRemoteVehicleStopsTheRunFast) {
  lose_vehicle("fast", false, "net-kill-fast");
}
TEST(RunNetwork, KilledRemoteVehicleStopsTheRunFastDiscoveryServer) {
  // The lease of a client is watched by the server, which tells the other clients it is gone.
  lose_vehicle("fast", false, "net-kill-fast-ds", "netns-lab-ds");
}
TEST(RunNetwork, LostLinkOfTheVehicleHostStopsTheRunCyclone) {
  lose_vehicle("cyclone", true, "net-link-cyclone");
}
TEST(RunNetwork, LostLinkOfTheVehicleHostStopsTheRunFast) {
  lose_vehicle("fast", true, "net-link-fast");
}

// Bad profiles are refused before any participant exists (no namespaces needed): exit 2 and a
// message naming the profile, file and field.
TEST(RunNetwork, BadProfilesAreRefusedWithExitTwo) {
  const auto dir = fresh_dir("net-bad");
  auto refused = [&](const std::vector<std::string>& args, const std::string& expected) {
    std::string log;
    EXPECT_EQ(run(args, dir, log, 20s), 2) << log;
    EXPECT_NE(log.find(expected), std::string::npos) << "expected '" << expected << "' in\n" << log;
  };
  const std::vector<std::string> component{"component", "road", "--run",    "x",
                                           "--domain",  "3",    "--network"};
  auto with_net = [&](const std::string& n) {
    auto a = component;
    a.push_back(n);
    return a;
  };
  refused(with_net("no-such-site"), "unknown network profile");
  refused({"run", "--duration-s", "0.1", "--network", "no-such-site", "--out", dir.string()},
          "unknown network profile");
  const auto malformed = dir / "malformed.textproto";
  std::ofstream(malformed) << "hosts { address: \"10.1.0.1\" }\nhosts { adress: \"10.1.0.2\" }\n";
  refused(with_net(malformed.string()), "malformed.textproto:2:");
  const auto bad_address = dir / "bad-address.textproto";
  std::ofstream(bad_address) << "hosts { address: \"10.1.0.1\" }\nhosts { address: \"10.1.0\" }\n";
  refused(with_net(bad_address.string()), "bad-address.textproto:2:");
  refused(with_net(bad_address.string()), "hosts[1].address");
  // 127.0.0.1 is on this machine, but not on an interface of that name.
  const auto no_interface = dir / "no-interface.textproto";
  std::ofstream(no_interface) << "hosts { name: \"here\" address: \"127.0.0.1\" interface: "
                                 "\"nosuch0\" }\n";
  refused(with_net(no_interface.string()), "interface 'nosuch0' does not exist");
  // None of its addresses is here: the process refuses to start instead of guessing.
  refused(with_net(BUSRIDE_SOURCE_DIR "/configs/networks/netns-lab.textproto"),
          "none of the profile's host addresses");
  // Fast DDS's Discovery Server never meets a Cyclone participant: refused, not left to hang.
  refused({"run", "--duration-s", "0.1", "--network", "netns-lab-ds", "--dds-vehicle", "cyclone",
           "--out", dir.string()},
          "Fast DDS only");
  const auto unknown_server = dir / "unknown-server.textproto";
  std::ofstream(unknown_server) << "hosts { name: \"a\" address: \"10.1.0.1\" }\n"
                                   "fast_discovery_server { host: \"z\" }\n";
  refused(with_net(unknown_server.string()), "fast_discovery_server.host 'z'");
}

}  // namespace
}  // namespace busride::test
