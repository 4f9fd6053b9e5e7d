#pragma once
// A lossy loopback for a run (issue 14), on a kernel without netem (docs/networks.md#lossy-links:
// `tc qdisc ... netem` answers "Specified qdisc kind is unknown" here). Inside a network namespace
// of the test's own, nftables redirects every UDP datagram sent to the RTPS unicast ports of one
// DDS domain to a relay port (port + port_offset). The relay — a thread of the test, moved into
// that namespace —
//   - drops `loss` of them at random,
//   - delays the rest by `delay` ± `jitter` (uniform), so datagrams whose delays cross arrive out
//     of order (reordering),
//   - sends `duplicate` of them twice (each copy with its own delay),
// and sends each to the port it was meant for from 127.0.0.2, which the redirect rule lets pass.
// Nothing here leaves the namespace: its lo is the only interface it has. Seeded, so a run sees
// the same sequence of random decisions. The figures say what was done, for the test to check
// and print.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sched.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <future>
#include <map>
#include <mutex>
#include <queue>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace busride::test {

struct impairment {
  double loss = 0.05;
  std::chrono::microseconds delay{1000}, jitter{500};
  double duplicate = 0.01;
  std::uint32_t seed = 14;
};

class lossy_relay {
 public:
  struct figures {
    long received = 0, dropped = 0, duplicated = 0, delivered = 0, reordered = 0;
    long max_late_us = 0;  // the most a datagram left after its due time (the relay's own lag)
    // Participant announcements (SPDP DATA): the longest silence of any participant towards any
    // port, as sent to the relay and as delivered by it (a lease expires after 1 s of the latter).
    long max_spdp_gap_sent_ms = 0, max_spdp_gap_delivered_ms = 0;
  };
  static constexpr int port_offset = 10000;

  // Relays domain `domain`'s unicast ports of `participants` participant indices (Fast DDS
  // maxInitialPeersRange / Cyclone MaxAutoParticipantIndex + 1 of the shipped profiles: 32).
  lossy_relay(const std::string& netns, int domain, impairment how, int participants = 32)
      : how_(how) {
    const int first = 7410 + 250 * domain;  // RTPS: PB + DG·d + d1 (+ PG·i), d3 = d1 + 1
    for (int p = first; p < first + 2 * participants; ++p) ports_.push_back(p);
    stop_fd_ = ::eventfd(0, EFD_NONBLOCK);
    std::promise<std::string> started;
    auto result = started.get_future();
    thread_ = std::thread([this, netns, &started] { run(netns, started); });
    error_ = result.get();
  }
  ~lossy_relay() {
    const std::uint64_t one = 1;
    if (::write(stop_fd_, &one, sizeof one) < 0) {
    }
    if (thread_.joinable()) thread_.join();
    ::close(stop_fd_);
  }
  lossy_relay(const lossy_relay&) = delete;
  lossy_relay& operator=(const lossy_relay&) = delete;

  // "" once it relays; else why it cannot.
  const std::string& error() const { return error_; }
  figures counts() const {
    std::lock_guard lock(m_);
    return counts_;
  }
  // The nftables ruleset that sends the domain's datagrams through the relay (nft -f).
  std::string nft_rules() const {
    std::string map;
    for (const int p : ports_)
      map +=
          (map.empty() ? "" : ", ") + std::to_string(p) + " : " + std::to_string(p + port_offset);
    return "table ip busride_lossy {\n  chain out {\n"
           "    type nat hook output priority -100; policy accept;\n"
           "    ip saddr 127.0.0.2 return\n"  // the relay's own sends
           "    udp dport " +
           std::to_string(ports_.front()) + "-" + std::to_string(ports_.back()) +
           " redirect to :udp dport map { " + map + " }\n  }\n}\n";
  }

 private:
  // The GUID prefix of an RTPS message that carries a DATA from the SPDP writer (entity id
  // 0x000100c2), else "".
  static std::string spdp_sender(const char* b, std::size_t n) {
    if (n < 20 || std::memcmp(b, "RTPS", 4) != 0) return "";
    for (std::size_t at = 20; at + 4 <= n;) {
      const auto id = static_cast<unsigned char>(b[at]);
      const bool little = b[at + 1] & 1;
      const auto lo = static_cast<unsigned char>(b[at + 2]),
                 hi = static_cast<unsigned char>(b[at + 3]);
      const std::size_t len = little ? (lo | hi << 8) : (hi | lo << 8);
      if (id == 0x15 && at + 4 + 12 <= n && std::memcmp(b + at + 4 + 8, "\x00\x01\x00\xc2", 4) == 0)
        return std::string(b + 8, 12);
      if (len == 0) break;
      at += 4 + len;
    }
    return "";
  }
  struct silence {
    std::map<std::string, std::chrono::steady_clock::time_point> last;
    long max_ms = 0;
    void saw(const std::string& who, int port, std::chrono::steady_clock::time_point t) {
      if (who.empty()) return;
      auto [it, fresh] = last.try_emplace(who + std::to_string(port), t);
      if (!fresh)
        max_ms = std::max<long>(
            max_ms, std::chrono::duration_cast<std::chrono::milliseconds>(t - it->second).count());
      it->second = t;
    }
  };
  silence sent_, delivered_;

  struct datagram {
    std::chrono::steady_clock::time_point due;
    long order;  // arrival order, to count reordering
    int port;
    std::vector<char> bytes;
    bool operator>(const datagram& o) const { return due > o.due; }
  };

  void run(const std::string& netns, std::promise<std::string>& started) {
    std::vector<int> fds;
    int out = -1;
    auto fail = [&](const std::string& why) {
      const std::string reason = std::strerror(errno);
      for (const int fd : fds) ::close(fd);
      if (out >= 0) ::close(out);
      started.set_value(why + ": " + reason);
    };
    // Only this thread moves: its sockets are the namespace's.
    const int ns = ::open(("/run/netns/" + netns).c_str(), O_RDONLY | O_CLOEXEC);
    if (ns < 0) return fail("cannot open /run/netns/" + netns);
    const int entered = ::setns(ns, CLONE_NEWNET);
    ::close(ns);
    if (entered != 0) return fail("cannot enter namespace " + netns);
    auto address = [](const char* ip, int port) {
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons(static_cast<std::uint16_t>(port));
      ::inet_pton(AF_INET, ip, &a.sin_addr);
      return a;
    };
    for (const int p : ports_) {
      const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
      const auto a = address("127.0.0.1", p + port_offset);
      if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
        if (fd >= 0) ::close(fd);
        return fail("cannot bind relay port " + std::to_string(p + port_offset));
      }
      fds.push_back(fd);
    }
    out = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    const auto from = address("127.0.0.2", 0);
    if (out < 0 || ::bind(out, reinterpret_cast<const sockaddr*>(&from), sizeof from) != 0)
      return fail("cannot bind the relay's sender to 127.0.0.2");
    started.set_value("");

    std::mt19937_64 rng(how_.seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    auto delay = [&] {
      const double j = (2 * unit(rng) - 1) * static_cast<double>(how_.jitter.count());
      return std::chrono::microseconds(how_.delay.count() + static_cast<long>(j));
    };
    std::priority_queue<datagram, std::vector<datagram>, std::greater<>> queue;
    std::vector<pollfd> polled;
    for (const int fd : fds) polled.push_back({fd, POLLIN, 0});
    polled.push_back({stop_fd_, POLLIN, 0});
    long arrivals = 0, last_delivered = -1;
    std::vector<char> buf(65536);
    for (;;) {
      const auto now = std::chrono::steady_clock::now();
      timespec wait{0, 50'000'000};
      if (!queue.empty()) {
        const auto left = std::max<std::chrono::nanoseconds>(queue.top().due - now, {});
        wait = {0, static_cast<long>(std::min<long long>(left.count(), 50'000'000))};
      }
      ::ppoll(polled.data(), polled.size(), &wait, nullptr);
      if (polled.back().revents & POLLIN) break;
      for (std::size_t i = 0; i < fds.size(); ++i) {
        if (!(polled[i].revents & POLLIN)) continue;
        for (;;) {
          const ssize_t n = ::recv(fds[i], buf.data(), buf.size(), 0);
          if (n < 0) break;
          std::lock_guard lock(m_);
          ++counts_.received;
          const long order = arrivals++;
          sent_.saw(spdp_sender(buf.data(), static_cast<std::size_t>(n)), ports_[i],
                    std::chrono::steady_clock::now());
          counts_.max_spdp_gap_sent_ms = sent_.max_ms;
          if (unit(rng) < how_.loss) {
            ++counts_.dropped;
            continue;
          }
          const auto at = std::chrono::steady_clock::now();
          std::vector<char> bytes(buf.begin(), buf.begin() + n);
          if (unit(rng) < how_.duplicate) {
            ++counts_.duplicated;
            queue.push({at + delay(), order, ports_[i], bytes});
          }
          queue.push({at + delay(), order, ports_[i], std::move(bytes)});
        }
      }
      const auto t = std::chrono::steady_clock::now();
      while (!queue.empty() && queue.top().due <= t) {
        const auto& d = queue.top();
        const auto to = address("127.0.0.1", d.port);
        ::sendto(out, d.bytes.data(), d.bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to),
                 sizeof to);
        std::lock_guard lock(m_);
        ++counts_.delivered;
        delivered_.saw(spdp_sender(d.bytes.data(), d.bytes.size()), d.port, t);
        counts_.max_spdp_gap_delivered_ms = delivered_.max_ms;
        counts_.max_late_us = std::max<long>(
            counts_.max_late_us,
            std::chrono::duration_cast<std::chrono::microseconds>(t - d.due).count());
        if (d.order < last_delivered)
          ++counts_.reordered;
        else
          last_delivered = d.order;
        queue.pop();
      }
    }
    for (const int fd : fds) ::close(fd);
    ::close(out);
  }

  impairment how_;
  std::vector<int> ports_;
  int stop_fd_ = -1;
  std::thread thread_;
  std::string error_;
  mutable std::mutex m_;
  figures counts_;
};

}  // namespace busride::test
