#pragma once
// What a rig engineer measures around `busride run --realtime` (issue 25), for the real-time
// benchmark and tests:
//  - wakeup_probe: the machine's own wake-up latency, cyclictest's method — a thread (SCHED_FIFO
//    when allowed) sleeping to absolute 1 ms deadlines on CLOCK_MONOTONIC, recording how late
//    each wake-up is;
//  - closed_loop_rig: a device and a listener on UDP loopback. It sends a floor acceleration
//    line per 1 ms (`--sensor floor:SEAT=udp:...`, device time k ms) and receives the run's
//    answer lines (`--output-to body:SEAT=udp:...`, time first), and measures sample k sent →
//    answer k received.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "busride/common/cpu_affinity.hpp"

namespace busride::test {

inline std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

inline void sleep_until_ns(std::int64_t t) {
  timespec ts{static_cast<time_t>(t / 1'000'000'000), static_cast<long>(t % 1'000'000'000)};
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// SCHED_FIFO for the calling thread; false when not allowed.
inline bool try_fifo(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &p) == 0;
}

// Percentiles of a list of ns figures, in µs.
struct figures {
  double p50_us = 0, p99_us = 0, p999_us = 0, max_us = 0;
  std::size_t count = 0;
  std::size_t over_1ms = 0;  // later than one period
};
inline figures summarize(std::vector<std::int64_t> v) {
  figures f;
  f.count = v.size();
  if (v.empty()) return f;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
    return static_cast<double>(v[std::min(i, v.size() - 1)]) / 1e3;
  };
  f.p50_us = at(0.50), f.p99_us = at(0.99), f.p999_us = at(0.999), f.max_us = at(1.0);
  f.over_1ms = static_cast<std::size_t>(
      v.end() - std::upper_bound(v.begin(), v.end(), std::int64_t{1'000'000}));
  return f;
}

// cpu >= 0: the probe stays on that CPU. An unpinned probe runs wherever the scheduler puts it
// (mostly an idle CPU), so it cannot see a stall of the other CPU; one probe per CPU does.
class wakeup_probe {
 public:
  explicit wakeup_probe(int priority = 80, int cpu = -1) {
    late_.reserve(4'000'000);
    thread_ = std::thread([this, priority, cpu] {
      if (cpu >= 0) try {
          common::pin_to_cpu(cpu, "wakeup_probe");  // this thread only
          pinned_ = true;
        } catch (const std::exception&) {
          pinned_ = false;
        }
      fifo_ = try_fifo(priority);
      auto next = monotonic_ns() + 1'000'000;
      while (!stop_.load(std::memory_order_relaxed)) {
        sleep_until_ns(next);
        late_.push_back(monotonic_ns() - next);
        next += 1'000'000;
      }
    });
  }
  // Stops it; the lateness of every wake-up.
  figures stop() {
    stop_ = true;
    thread_.join();
    return summarize(late_);
  }
  bool fifo() const { return fifo_; }
  bool pinned() const { return pinned_; }
  ~wakeup_probe() {
    if (thread_.joinable()) stop();
  }

 private:
  std::vector<std::int64_t> late_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> fifo_{false};
  std::atomic<bool> pinned_{false};
  std::thread thread_;
};

class closed_loop_rig {
 public:
  // steps: the run's last step; the device sends steps 0..steps (0.8 m/s² at 4 Hz).
  closed_loop_rig(int send_port, int listen_port, std::int64_t steps)
      : steps_(steps), sent_(steps + 1, 0), answered_(steps + 1, 0), answers_(steps + 1, 0) {
    tx_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    rx_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    to_ = loopback(send_port);
    const sockaddr_in me = loopback(listen_port);
    if (tx_ < 0 || rx_ < 0 || ::bind(rx_, reinterpret_cast<const sockaddr*>(&me), sizeof me) != 0)
      std::perror("closed_loop_rig: socket");
    listener_ = std::thread([this] { listen(); });
  }
  ~closed_loop_rig() {
    stop_ = true;
    if (sender_.joinable()) sender_.join();
    if (listener_.joinable()) listener_.join();
    ::close(tx_);
    ::close(rx_);
  }
  // Starts the device (once the run's sensor listens): the header, then one line per 1 ms on
  // absolute deadlines.
  void start_device() {
    sender_ = std::thread([this] {
      try_fifo(70);
      send_text("time_s,row3.floor.acc_z\n");
      auto next = monotonic_ns() + 1'000'000;
      char line[64];
      for (std::int64_t k = 0; k <= steps_ && !stop_; ++k, next += 1'000'000) {
        sleep_until_ns(next);
        const double a = 0.8 * std::sin(2 * M_PI * 4 * static_cast<double>(k) / 1000.0);
        std::snprintf(line, sizeof line, "%lld.%03lld,%.9f\n", static_cast<long long>(k / 1000),
                      static_cast<long long>(k % 1000), a);
        sent_[static_cast<std::size_t>(k)] = monotonic_ns();
        send_text(line);
      }
    });
  }
  void wait_device() {
    if (sender_.joinable()) sender_.join();
  }
  // Answers received per step (each should be 1), and sample k sent → answer k received.
  const std::vector<int>& answers() const { return answers_; }
  std::vector<std::int64_t> latencies() const {
    std::vector<std::int64_t> v;
    for (std::size_t k = 0; k < sent_.size(); ++k)
      if (answered_[k] && sent_[k]) v.push_back(answered_[k] - sent_[k]);
    return v;
  }
  void stop_listening() {
    stop_ = true;
    if (listener_.joinable()) listener_.join();
  }

 private:
  static sockaddr_in loopback(int port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return a;
  }
  void send_text(const std::string& text) {
    ::sendto(tx_, text.data(), text.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_);
  }
  void listen() {
    try_fifo(70);
    char buf[65536];
    std::string pending;
    while (!stop_) {
      pollfd p{rx_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const auto n = ::recv(rx_, buf, sizeof buf, 0);
      const auto now = monotonic_ns();
      if (n <= 0) continue;
      pending.append(buf, static_cast<std::size_t>(n));
      for (std::size_t eol; (eol = pending.find('\n')) != std::string::npos;
           pending.erase(0, eol + 1)) {
        const std::string line = pending.substr(0, eol);
        char* end = nullptr;
        const double t = std::strtod(line.c_str(), &end);
        if (end == line.c_str()) continue;  // the header
        const auto k = std::llround(t * 1000.0);
        if (k < 0 || k > steps_) continue;
        ++answers_[static_cast<std::size_t>(k)];
        if (!answered_[static_cast<std::size_t>(k)]) answered_[static_cast<std::size_t>(k)] = now;
      }
    }
  }

  std::int64_t steps_;
  std::vector<std::int64_t> sent_, answered_;
  std::vector<int> answers_;
  int tx_ = -1, rx_ = -1;
  sockaddr_in to_{};
  std::atomic<bool> stop_{false};
  std::thread sender_, listener_;
};

}  // namespace busride::test
