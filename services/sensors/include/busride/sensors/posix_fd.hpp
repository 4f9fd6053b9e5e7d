#pragma once
// Small POSIX helpers shared by the device streams and sinks: an owning file descriptor, the
// monotonic clock in int64 ns, and the raw 8N1 serial line set-up.
#include <string>
#include <utility>

#include "busride/common/time.hpp"

namespace busride::sensors {

// Owns one file descriptor; closes it on destruction. Move-only.
class unique_fd {
 public:
  unique_fd() = default;
  explicit unique_fd(int fd) : fd_(fd) {}
  unique_fd(unique_fd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  unique_fd& operator=(unique_fd&& o) noexcept {
    if (this != &o) reset(std::exchange(o.fd_, -1));
    return *this;
  }
  unique_fd(const unique_fd&) = delete;
  unique_fd& operator=(const unique_fd&) = delete;
  ~unique_fd() { reset(); }

  int get() const { return fd_; }
  explicit operator bool() const { return fd_ >= 0; }
  int release() { return std::exchange(fd_, -1); }
  void reset(int fd = -1);  // closes the current descriptor (errors of close are ignored)

 private:
  int fd_ = -1;
};

// CLOCK_MONOTONIC now, ns. Every deadline of the streams and the emulator is on this clock.
common::time_ns monotonic_now();

// "<what>: <strerror(errno)>" for messages.
std::string errno_message(const std::string& what, int err);

// Puts a terminal into raw 8N1 at `baud` (one of supported_baud_rates()): no echo, no line
// discipline, no flow control, VMIN = VTIME = 0 (readers wait with poll). Throws
// std::runtime_error saying which call failed and why (e.g. not a terminal); the caller adds
// the device's name.
void configure_serial_raw_8n1(int fd, int baud);

// Makes `fd` non-blocking. Throws std::runtime_error naming `name` on failure.
void set_nonblocking(int fd, const std::string& name);

}  // namespace busride::sensors
