#include "busride/sensors/posix_fd.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace busride::sensors {

namespace {

speed_t baud_constant(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 576000:
      return B576000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 1152000:
      return B1152000;
    case 1500000:
      return B1500000;
    case 2000000:
      return B2000000;
    case 2500000:
      return B2500000;
    case 3000000:
      return B3000000;
    case 3500000:
      return B3500000;
    case 4000000:
      return B4000000;
    default:
      throw std::invalid_argument("unsupported baud rate " + std::to_string(baud));
  }
}

}  // namespace

void unique_fd::reset(int fd) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
}

common::time_ns monotonic_now() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<common::time_ns>(ts.tv_sec) * common::ns_per_second + ts.tv_nsec;
}

std::string errno_message(const std::string& what, int err) {
  return what + ": " + std::strerror(err);
}

void configure_serial_raw_8n1(int fd, int baud) {
  const speed_t speed = baud_constant(baud);
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0)
    throw std::runtime_error(errno_message("not a serial line (tcgetattr)", errno));
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0)
    throw std::runtime_error(errno_message("cannot set " + std::to_string(baud) + " baud", errno));
  if (::tcsetattr(fd, TCSANOW, &tio) != 0)
    throw std::runtime_error(errno_message("cannot configure raw 8N1 (tcsetattr)", errno));
}

void set_nonblocking(int fd, const std::string& name) {
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0)
    throw std::runtime_error(errno_message(name + ": cannot make non-blocking", errno));
}

}  // namespace busride::sensors
