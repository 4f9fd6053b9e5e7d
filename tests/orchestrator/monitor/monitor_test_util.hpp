#pragma once
// What the monitor tests need of HTTP and sockets, over plain POSIX sockets on loopback: a GET,
// a client that connects and then never reads, the TCP sockets a process listens on (from
// /proc), and the monitor's URL as the log prints it.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace busride::test {

inline int connect_to(const std::string& address, int port, int rcvbuf = 0) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error("socket failed");
  if (rcvbuf > 0) ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<std::uint16_t>(port));
  ::inet_pton(AF_INET, address.c_str(), &sa.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0) {
    ::close(fd);
    throw std::runtime_error("cannot connect to " + address + ":" + std::to_string(port));
  }
  return fd;
}

inline void send_all(int fd, const std::string& text) {
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::send(fd, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (n <= 0) throw std::runtime_error("send failed");
    done += static_cast<std::size_t>(n);
  }
}

struct http_reply {
  int status = 0;
  std::string body;
};

// GET path (Connection: close), within `timeout`.
inline http_reply http_get(const std::string& address, int port, const std::string& path,
                           std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const int fd = connect_to(address, port);
  std::string text;
  try {
    send_all(fd, "GET " + path + " HTTP/1.1\r\nHost: " + address + "\r\nConnection: close\r\n\r\n");
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) throw std::runtime_error("GET " + path + ": timed out");
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[65536];
      const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
      if (n < 0) throw std::runtime_error("GET " + path + ": recv failed");
      if (n == 0) break;
      text.append(chunk, static_cast<std::size_t>(n));
    }
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  http_reply r;
  const auto sp = text.find(' ');
  if (sp != std::string::npos) r.status = std::atoi(text.c_str() + sp + 1);
  const auto head_end = text.find("\r\n\r\n");
  if (head_end != std::string::npos) r.body = text.substr(head_end + 4);
  return r;
}

// Connects, asks for the event stream, and then never reads: the server's writes pile up in a
// small receive buffer until they block. Closed by the destructor.
struct stalled_client {
  int fd = -1;
  stalled_client(const std::string& address, int port) {
    fd = connect_to(address, port, 4096);
    send_all(fd, "GET /api/events HTTP/1.1\r\nHost: " + address + "\r\n\r\n");
  }
  ~stalled_client() {
    if (fd >= 0) ::close(fd);
  }
  stalled_client(const stalled_client&) = delete;
  stalled_client& operator=(const stalled_client&) = delete;
};

// "ADDRESS:PORT" of every TCP socket process `pid` listens on: its socket inodes from
// /proc/PID/fd, looked up in /proc/PID/net/tcp and tcp6 (state 0A, LISTEN).
inline std::vector<std::string> listening_addresses(pid_t pid) {
  std::set<std::string> inodes;
  const std::filesystem::path fds = "/proc/" + std::to_string(pid) + "/fd";
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(fds, ec)) {
    const auto target = std::filesystem::read_symlink(e.path(), ec).string();
    if (target.starts_with("socket:[")) inodes.insert(target.substr(8, target.size() - 9));
  }
  std::vector<std::string> out;
  for (const char* table : {"tcp", "tcp6"}) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/net/" + table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::string sl, local, remote, state, queues, timer, retr, uid, timeout, inode;
      f >> sl >> local >> remote >> state >> queues >> timer >> retr >> uid >> timeout >> inode;
      if (state != "0A" || !inodes.count(inode)) continue;
      const auto colon = local.find(':');
      const int port = std::stoi(local.substr(colon + 1), nullptr, 16);
      std::string address;
      if (std::string(table) == "tcp") {
        const auto raw =
            static_cast<std::uint32_t>(std::stoul(local.substr(0, colon), nullptr, 16));
        in_addr a{};
        a.s_addr = raw;  // the kernel prints the address in host order of its bytes
        address = ::inet_ntoa(a);
      } else {
        address = "[" + local.substr(0, colon) + "]";
      }
      out.push_back(address + ":" + std::to_string(port));
    }
  }
  return out;
}

// The port of "monitor: http://ADDRESS:PORT/" in a log; 0 when it is not there (yet).
inline int monitor_port(const std::string& log) {
  std::smatch m;
  static const std::regex re(R"(monitor: http://[^:/]+:(\d+)/)");
  return std::regex_search(log, m, re) ? std::stoi(m[1]) : 0;
}

}  // namespace busride::test
