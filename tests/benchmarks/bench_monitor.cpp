// What `busride run --monitor` costs the step path (issue 29: under 1 % of the step budget):
// µs per step of the same scenario (county29, front passenger + row 3, ISO 8608 class C at
// 60 km/h, 1 kHz, 5 s, strict lockstep, Fast DDS) without the monitor, with it and no client,
// and with it and a browser-like client reading the event stream all along, and with
// --timeseries (the orchestrator reading the same rows, no monitor); the four are run
// in turn, three rounds, so that a loaded machine shifts all of them alike. Printed: each run's
// µs/step and grant p50, the medians, and the difference to the run without the monitor as a
// share of a 1 ms real-time step. Figures, not pass/fail.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "bench_util.hpp"

namespace {

struct figures {
  double us_per_step = -1, p50_us = -1;
  std::uint64_t bytes_read = 0;
};

// Reads the monitor's event stream until the server closes it.
void read_events(int port, std::atomic<std::uint64_t>& bytes) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<std::uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &sa.sin_addr);
  if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0) {
    if (fd >= 0) ::close(fd);
    return;
  }
  const std::string get = "GET /api/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  if (::send(fd, get.data(), get.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(get.size())) {
    char buf[65536];
    for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;)
      bytes += static_cast<std::uint64_t>(n);
  }
  ::close(fd);
}

figures run(const std::vector<std::string>& args, bool client) {
  std::string cmd = busride::bench::busride_exe;
  for (const auto& a : args) cmd += " " + a;
  cmd += " 2>&1";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  figures f;
  if (!p) return f;
  std::atomic<std::uint64_t> bytes{0};
  std::thread reader;
  static const std::regex url(R"(monitor: http://127\.0\.0\.1:(\d+)/)");
  char line[2048];
  while (std::fgets(line, sizeof line, p)) {
    std::cmatch m;
    if (client && !reader.joinable() && std::regex_search(line, m, url))
      reader = std::thread(read_events, std::atoi(m[1].first), std::ref(bytes));
    if (const char* s = std::strstr(line, " us/step)")) {
      const char* open = s;
      while (open > line && *open != '(') --open;
      f.us_per_step = std::atof(open + 1);
    }
    if (const char* s = std::strstr(line, "latency over")) {
      if (const char* q = std::strstr(s, "p50 ")) f.p50_us = std::atof(q + 4);
    }
  }
  ::pclose(p);
  if (reader.joinable()) reader.join();
  f.bytes_read = bytes;
  return f;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? -1 : v[v.size() / 2];
}

}  // namespace

int main() {
  busride::bench::use_loopback_profiles();
  const std::string dir = "/tmp/busride-bench-monitor-" + std::to_string(::getpid());
  const std::vector<std::string> base{"run",
                                      "--preset",
                                      "county29",
                                      "--seats",
                                      "front_passenger,row3",
                                      "--road",
                                      "iso8608",
                                      "--iso-class",
                                      "C",
                                      "--speed-kmh",
                                      "60",
                                      "--rate-hz",
                                      "1000",
                                      "--duration-s",
                                      "5",
                                      "--dds",
                                      "fast"};
  struct variant {
    const char* name;
    std::vector<std::string> extra;
    bool client;
  };
  // --timeseries: the orchestrator reads the floor and body rows as the monitor does, without
  // the monitor's own work (rating, plot rows, frames): what reading them costs by itself.
  const std::vector<variant> variants{{"no monitor", {}, false},
                                      {"--timeseries", {"--timeseries"}, false},
                                      {"monitor, no client", {"--monitor", "0"}, false},
                                      {"monitor, 1 client", {"--monitor", "0"}, true}};
  std::vector<std::vector<double>> us(variants.size()), p50(variants.size());
  std::printf("%-20s %6s %10s %10s %12s\n", "variant", "round", "us/step", "grant p50",
              "client bytes");
  for (int round = 1; round <= 3; ++round)
    for (std::size_t v = 0; v < variants.size(); ++v) {
      auto args = base;
      args.insert(args.end(), variants[v].extra.begin(), variants[v].extra.end());
      args.insert(args.end(), {"--out", dir + "/" + std::to_string(v)});
      const auto f = run(args, variants[v].client);
      us[v].push_back(f.us_per_step);
      p50[v].push_back(f.p50_us);
      std::printf("%-20s %6d %10.1f %10.1f %12llu\n", variants[v].name, round, f.us_per_step,
                  f.p50_us, static_cast<unsigned long long>(f.bytes_read));
      std::fflush(stdout);
    }
  const double base_us = median(us[0]);
  std::printf("\nmedians (3 rounds); the difference as a share of a 1 ms real-time step:\n");
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const double m = median(us[v]);
    std::printf(
        "%-20s %8.1f us/step  grant p50 %8.1f us  %+7.1f us/step  %+6.2f %% of 1 ms  "
        "x%.3f\n",
        variants[v].name, m, median(p50[v]), m - base_us, (m - base_us) / 10.0,
        base_us > 0 ? m / base_us : 0.0);
  }
  std::string rm = "rm -rf " + dir;
  return std::system(rm.c_str()) == 0 ? 0 : 1;
}
