#include "busride/sensors/sensor_source.hpp"

#include <charconv>

#include "busride/common/error.hpp"

namespace busride::sensors {

namespace {

[[noreturn]] void fail(std::string_view option, std::string_view text, const std::string& why) {
  throw common::input_error(std::string(option) + " '" + std::string(text) + "'", why);
}

template <class T>
bool parse_whole(std::string_view s, T& out) {
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

std::string baud_list() {
  std::string out;
  for (int b : supported_baud_rates()) out += (out.empty() ? "" : ", ") + std::to_string(b);
  return out;
}

device_uri parse_uri(std::string_view text, std::string_view option, bool sink) {
  device_uri u;
  u.text = std::string(text);
  const std::string_view std_name = sink ? "stdout" : "stdin";
  if (text == std_name || text == "-") {
    u.kind = device_kind::standard_stream;
    return u;
  }
  const auto colon = text.find(':');
  const std::string usage =
      std::string("expected file:PATH, serial:DEVICE[@BAUD], udp:HOST:PORT or ") +
      std::string(std_name);
  if (colon == std::string_view::npos) fail(option, text, "no scheme; " + usage);
  const std::string_view scheme = text.substr(0, colon);
  const std::string_view rest = text.substr(colon + 1);
  if (scheme == "file") {
    if (rest.empty()) fail(option, text, "file: needs a path");
    u.kind = device_kind::file;
    u.path = std::string(rest);
    return u;
  }
  if (scheme == "serial") {
    u.kind = device_kind::serial;
    u.baud = default_baud;
    std::string_view dev = rest;
    if (const auto at = rest.rfind('@'); at != std::string_view::npos) {
      dev = rest.substr(0, at);
      const std::string_view b = rest.substr(at + 1);
      if (!parse_whole(b, u.baud))
        fail(option, text, "baud rate '" + std::string(b) + "' is not a whole number");
      bool known = false;
      for (int s : supported_baud_rates()) known = known || s == u.baud;
      if (!known)
        fail(option, text,
             "unsupported baud rate " + std::to_string(u.baud) + " (supported: " + baud_list() +
                 ")");
    }
    if (dev.empty())
      fail(option, text, "serial: needs a device path, e.g. serial:/dev/ttyUSB0@921600");
    u.path = std::string(dev);
    return u;
  }
  if (scheme == "udp") {
    const auto pc = rest.rfind(':');
    if (pc == std::string_view::npos || pc == 0)
      fail(option, text, "udp: needs HOST:PORT, e.g. udp:127.0.0.1:5005");
    std::string_view host = rest.substr(0, pc);
    if (host.size() > 2 && host.front() == '[' && host.back() == ']')
      host = host.substr(1, host.size() - 2);
    const std::string_view port = rest.substr(pc + 1);
    unsigned p = 0;
    if (!parse_whole(port, p) || p > 65535)
      fail(option, text, "port '" + std::string(port) + "' is not in 0..65535");
    if (sink && p == 0) fail(option, text, "a UDP sink needs a port other than 0");
    u.kind = device_kind::udp;
    u.host = std::string(host);
    u.port = static_cast<std::uint16_t>(p);
    return u;
  }
  fail(option, text, "unknown scheme '" + std::string(scheme) + "'; " + usage);
}

}  // namespace

const std::vector<int>& supported_baud_rates() {
  // Those with a Linux termios constant (B9600 .. B4000000), so cfsetspeed can set them.
  static const std::vector<int> rates{9600,    19200,   38400,   57600,   115200,  230400,
                                      460800,  500000,  576000,  921600,  1000000, 1152000,
                                      1500000, 2000000, 2500000, 3000000, 3500000, 4000000};
  return rates;
}

std::string device_uri::to_string() const {
  switch (kind) {
    case device_kind::file:
      return "file:" + path;
    case device_kind::serial:
      return "serial:" + path + "@" + std::to_string(baud);
    case device_kind::udp:
      return "udp:" + (host.find(':') != std::string::npos ? "[" + host + "]" : host) + ":" +
             std::to_string(port);
    case device_kind::standard_stream:
      return text.empty() ? "stdin" : text;
  }
  return text;
}

device_uri parse_sensor_source(std::string_view text, std::string_view option) {
  return parse_uri(text, option, false);
}

device_uri parse_device_sink(std::string_view text, std::string_view option) {
  return parse_uri(text, option, true);
}

}  // namespace busride::sensors
