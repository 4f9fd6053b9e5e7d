// THE NETWORK TEST (docs/dds.md#the-network-rule): participants of both vendors with the shipped
// default profiles run inside a private network namespace that has lo plus a veth interface with a
// private address and a default route. The kernel's own views then have to show:
//  (a) every UDP/TCP socket bound to 127.0.0.0/8, with no exception. (Cyclone DDS 0.10 asks for
//      INADDR_ANY for its unicast receive sockets whatever the configuration — upstream
//      eclipse-cyclonedds#1923, #2090 — so busride_dds rewrites wildcard binds to loopback in its
//      processes: services/common/dds/src/loopback_bind.cpp. This test is what proves it.)
//  (b) not one packet transmitted on the veth (its tx counter), while traffic demonstrably flowed
//      on loopback (the clients got echoes) — and a deliberate packet to the veth subnet at the
//      end must move the counter, so the check can fail;
//  (c) no multicast group joined (no 239.255.0.1 in /proc/net/igmp).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "busride/dds/transport.hpp"
#include "netns_probe.hpp"
#include "skip_or_fail.hpp"

namespace dds = busride::dds;
using namespace std::chrono_literals;

namespace {

std::string run(const std::string& cmd) {
  std::string out;
  if (FILE* f = ::popen((cmd + " 2>/dev/null").c_str(), "r")) {
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
    ::pclose(f);
  }
  return out;
}
int sh(const std::string& cmd) {
  return std::system((cmd + " >/dev/null 2>&1").c_str());
}

// A namespace pair joined by a veth; removed again whatever happens.
struct netns {
  std::string name, far, dev, far_dev;
  bool ok = false;
  explicit netns(const std::string& tag)
      : name("busride-nettest-" + tag), far(name + "-far"), dev("brn" + tag), far_dev("brf" + tag) {
    ok =
        sh("ip netns add " + name) == 0 && sh("ip netns add " + far) == 0 &&
        // No IPv6, so the kernel itself sends no neighbour/router solicitations on the veth.
        sh("ip netns exec " + name +
           " sysctl -q -w net.ipv6.conf.all.disable_ipv6=1 net.ipv6.conf.default.disable_ipv6=1") ==
            0 &&
        sh("ip netns exec " + far +
           " sysctl -q -w net.ipv6.conf.all.disable_ipv6=1 net.ipv6.conf.default.disable_ipv6=1") ==
            0 &&
        sh("ip -n " + name + " link set lo up") == 0 &&
        sh("ip link add " + dev + " netns " + name + " type veth peer name " + far_dev + " netns " +
           far) == 0 &&
        sh("ip -n " + name + " addr add 10.213.0.1/24 dev " + dev) == 0 &&
        sh("ip -n " + name + " link set " + dev + " up") == 0 &&
        sh("ip -n " + far + " link set " + far_dev + " up") == 0 &&
        // Anything not for loopback would leave through the veth: make it go there, and count.
        sh("ip -n " + name + " route add default via 10.213.0.2 dev " + dev) == 0;
  }
  ~netns() {
    sh("ip netns del " + name);
    sh("ip netns del " + far);
  }
  long tx_packets() const {
    const std::string s =
        run("ip netns exec " + name + " cat /sys/class/net/" + dev + "/statistics/tx_packets");
    return s.empty() ? -1 : std::stol(s);
  }
};

pid_t spawn_in(const std::string& ns, const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<std::string> all = {"ip", "netns", "exec", ns};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::freopen("/dev/null", "w", stdout);
    ::execvp("ip", argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  int st = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (::waitpid(pid, &st, WNOHANG) == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    std::this_thread::sleep_for(20ms);  // reaping only
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &st, 0);
  return -1;
}

struct sock {
  std::string proto, local_ip, peer_ip;
  int local_port = 0;
  pid_t pid = 0;
  std::string line;
};

std::vector<sock> sockets_in(const std::string& ns) {
  std::vector<sock> out;
  const std::regex re(R"(^(\S+)\s+\S+\s+\d+\s+\d+\s+(\S+):(\d+|\*)\s+(\S+):(\S+)\s*(.*)$)");
  const std::regex pid_re(R"(pid=(\d+))");
  std::istringstream in(run("ip netns exec " + ns + " ss -uatnpH"));
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, re)) continue;
    sock s;
    s.proto = m[1];
    s.local_ip = m[2];
    s.local_port = m[3] == "*" ? 0 : std::stoi(m[3]);
    s.peer_ip = m[4];
    s.line = line;
    const std::string users = m[6];
    if (std::smatch pm; std::regex_search(users, pm, pid_re)) s.pid = std::stoi(pm[1]);
    out.push_back(s);
  }
  return out;
}

}  // namespace

TEST(dds_network, default_profiles_bind_and_send_only_on_loopback) {
  // A chroot or an unprivileged container cannot make namespaces: say so instead of failing.
  // Without namespaces, test_dds_loopback_sockets still checks every socket of a real run.
  BUSRIDE_SKIP_OR_FAIL_IF(busride::test::why_no_network_namespaces());
  netns ns(std::to_string(::getpid() % 100000));
  ASSERT_TRUE(ns.ok) << "could not build the test namespace " << ns.name;
  const int domain = dds::pick_domain_id(static_cast<std::uint64_t>(::getpid()));
  const std::string peer = BUSRIDE_DDS_PEER;
  // Clients stop once their echoes came back (after 3 s, for the socket reading below) or after
  // 20 s on a machine so loaded that discovery is slow; the echo servers are stopped after them.
  auto args = [&](const char* vendor, const char* name, const char* role) {
    return std::vector<std::string>{
        peer,     "--dds", vendor,      "--domain", std::to_string(domain), "--name", name,
        "--role", role,    "--seconds", "20",       "--min-seconds",        "3"};
  };
  std::this_thread::sleep_for(300ms);  // let the link settle before the first reading
  const long tx_before = ns.tx_packets();
  ASSERT_GE(tx_before, 0);
  // Both vendors, both roles: fast and cyclone echo servers, fast and cyclone clients.
  std::map<pid_t, std::string> vendor_of;
  const pid_t fe = spawn_in(ns.name, args("fast", "fast-echo", "echo"));
  const pid_t ce = spawn_in(ns.name, args("cyclone", "cyclone-echo", "echo"));
  const pid_t fc = spawn_in(ns.name, args("fast", "fast-client", "client"));
  const pid_t cc = spawn_in(ns.name, args("cyclone", "cyclone-client", "client"));
  vendor_of[fe] = vendor_of[fc] = "fast";
  vendor_of[ce] = vendor_of[cc] = "cyclone";
  std::this_thread::sleep_for(1500ms);  // observation point while all four are exchanging
  const auto socks = sockets_in(ns.name);
  const std::string igmp = run("ip netns exec " + ns.name + " cat /proc/net/igmp");
  EXPECT_EQ(wait_exit(fc, 25s), 0) << "fast client got no echo over loopback";
  EXPECT_EQ(wait_exit(cc, 25s), 0) << "cyclone client got no echo over loopback";
  for (pid_t echo : {fe, ce}) {
    ::kill(echo, SIGTERM);
    wait_exit(echo, 5s);
  }
  const long tx_after = ns.tx_packets();

  // (a) sockets
  std::set<pid_t> seen;
  std::set<int> rtps_unicast;
  for (int i = 0; i < 32; ++i)
    for (int d : {10, 11}) rtps_unicast.insert(7400 + 250 * domain + d + 2 * i);
  int on_rtps_ports = 0;
  for (const auto& s : socks) {
    seen.insert(s.pid);
    if (rtps_unicast.count(s.local_port)) ++on_rtps_ports;
    if (s.local_ip.rfind("127.", 0) == 0) continue;
    ADD_FAILURE() << "socket not on loopback (" << vendor_of[s.pid] << "): " << s.line;
  }
  for (pid_t p : {fe, ce, fc, cc})
    EXPECT_TRUE(seen.count(p)) << "no socket seen for pid " << p << " (" << vendor_of[p] << ")";
  EXPECT_GT(on_rtps_ports, 0) << "no socket on the domain's RTPS unicast ports: wrong domain?";
  std::printf("[ net ] %zu sockets, all on loopback (%d on RTPS unicast ports)\n", socks.size(),
              on_rtps_ports);

  // (b) nothing left through the non-loopback interface
  EXPECT_EQ(tx_after, tx_before) << "packets were transmitted on " << ns.dev;
  // (c) no multicast membership (239.255.0.1 is 0100FFEF in /proc/net/igmp)
  EXPECT_EQ(igmp.find("0100FFEF"), std::string::npos) << igmp;

  // The counter check can fail: one datagram to the veth subnet must move it.
  sh("ip netns exec " + ns.name + " bash -c 'echo x > /dev/udp/10.213.0.2/9'");
  std::this_thread::sleep_for(200ms);
  EXPECT_GT(ns.tx_packets(), tx_after) << "tx counter did not see a deliberate packet";
}
