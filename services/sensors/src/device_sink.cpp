#include "busride/sensors/device_sink.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "busride/common/error.hpp"
#include "busride/sensors/posix_fd.hpp"

namespace busride::sensors {

namespace {

// Waits until `fd` is writable or `deadline` passes; throws naming `name` on timeout or hang-up.
void wait_writable(int fd, common::time_ns deadline, const std::string& name) {
  while (true) {
    pollfd p{fd, POLLOUT, 0};
    const common::time_ns left = std::max<common::time_ns>(0, deadline - monotonic_now());
    const timespec ts{static_cast<time_t>(left / common::ns_per_second),
                      static_cast<long>(left % common::ns_per_second)};
    const int r = ::ppoll(&p, 1, &ts, nullptr);
    if (r > 0) {
      if (p.revents & (POLLERR | POLLHUP | POLLNVAL))
        throw std::runtime_error(name + ": the other end hung up");
      return;
    }
    if (r == 0) throw std::runtime_error(name + ": not draining, write timed out");
    if (errno != EINTR) throw std::runtime_error(errno_message(name + ": poll", errno));
  }
}

// A descriptor written byte-wise: a serial line, a pipe, stdout, a file.
class fd_sink final : public line_sink {
 public:
  fd_sink(unique_fd owned, int fd, std::string name)
      : line_sink(std::move(name)), owned_(std::move(owned)), fd_(fd) {}
  void write(std::string_view bytes, common::time_ns deadline) override {
    while (!bytes.empty()) {
      const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
      if (n > 0) {
        bytes.remove_prefix(static_cast<std::size_t>(n));
      } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        wait_writable(fd_, deadline, name());
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else {
        throw std::runtime_error(errno_message(name() + ": write failed", n < 0 ? errno : EIO));
      }
    }
  }
  void close() override {
    if (!owned_) return;
    if (::close(owned_.release()) != 0)
      throw std::runtime_error(errno_message(name() + ": close failed", errno));
  }

 private:
  unique_fd owned_;  // empty for stdout
  int fd_;
};

// One datagram per write, sent (never connected: a DAQ does not care whether anyone listens, and
// an unconnected socket does not report the ICMP "port unreachable" of a reader not yet bound).
class udp_sink final : public line_sink {
 public:
  udp_sink(unique_fd fd, sockaddr_storage to, socklen_t len, std::string name)
      : line_sink(std::move(name)), fd_(std::move(fd)), to_(to), len_(len) {}
  void write(std::string_view bytes, common::time_ns deadline) override {
    while (true) {
      const ssize_t n = ::sendto(fd_.get(), bytes.data(), bytes.size(), 0,
                                 reinterpret_cast<const sockaddr*>(&to_), len_);
      if (n == static_cast<ssize_t>(bytes.size())) return;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
        wait_writable(fd_.get(), deadline, name());
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else {
        throw std::runtime_error(errno_message(
            name() + ": sending a datagram of " + std::to_string(bytes.size()) + " bytes failed",
            n < 0 ? errno : EMSGSIZE));
      }
    }
  }

 private:
  unique_fd fd_;
  sockaddr_storage to_;
  socklen_t len_;
};

}  // namespace

std::unique_ptr<line_sink> open_line_sink(const device_uri& target) {
  const std::string name = target.to_string();
  switch (target.kind) {
    case device_kind::standard_stream:
      return std::make_unique<fd_sink>(unique_fd{}, 1, "stdout");
    case device_kind::file: {
      unique_fd fd(::open(target.path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
      if (!fd) throw common::input_error(name, errno_message("cannot create", errno));
      const int raw = fd.get();
      return std::make_unique<fd_sink>(std::move(fd), raw, name);
    }
    case device_kind::serial: {
      unique_fd fd(::open(target.path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
      if (!fd)
        throw common::input_error(name, errno_message("cannot open the serial device", errno));
      try {
        configure_serial_raw_8n1(fd.get(), target.baud);
      } catch (const std::runtime_error& e) {
        throw common::input_error(name, e.what());
      }
      const int raw = fd.get();
      return std::make_unique<fd_sink>(std::move(fd), raw, name);
    }
    case device_kind::udp: {
      addrinfo hints{};
      hints.ai_family = AF_UNSPEC;
      hints.ai_socktype = SOCK_DGRAM;
      hints.ai_flags = AI_NUMERICSERV;
      addrinfo* res = nullptr;
      const std::string port = std::to_string(target.port);
      if (const int rc = ::getaddrinfo(target.host.c_str(), port.c_str(), &hints, &res); rc != 0)
        throw common::input_error(name,
                                  "cannot resolve '" + target.host + "': " + ::gai_strerror(rc));
      std::unique_ptr<addrinfo, decltype(&::freeaddrinfo)> guard(res, ::freeaddrinfo);
      unique_fd fd(::socket(res->ai_family, res->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
      if (!fd) throw common::input_error(name, errno_message("cannot create a UDP socket", errno));
      sockaddr_storage to{};
      std::memcpy(&to, res->ai_addr, res->ai_addrlen);
      return std::make_unique<udp_sink>(std::move(fd), to, res->ai_addrlen, name);
    }
  }
  throw std::logic_error("unknown device kind");
}

}  // namespace busride::sensors
