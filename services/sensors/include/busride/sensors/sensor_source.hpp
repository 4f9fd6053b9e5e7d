#pragma once
// Where a live sensor stream comes from, or where a device stream goes to (issue 10): the URIs of
// `busride run --sensor KIND:TARGET=SOURCE`, `--output-to` and `busride emulate-device --to`.
//
//   file:PATH                 a CSV file (read to its end; or written, for a sink)
//   serial:DEVICE[@BAUD]      a serial line, raw 8N1 (termios); BAUD defaults to 115200
//   udp:HOST:PORT             UDP datagrams; a source binds HOST:PORT, a sink sends to it
//   stdin / stdout            the process's standard input (source) or output (sink)
//
// Serial bandwidth (docs/hardware-in-the-loop.md#serial-bandwidth): an ASCII CSV line of 20–28
// bytes at 115 200 baud carries about 410 lines/s, so a 1 kHz stream needs 460 800 baud or more;
// rates up to 4 000 000 are accepted.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace busride::sensors {

enum class device_kind { file, serial, udp, standard_stream };

struct device_uri {
  device_kind kind = device_kind::file;
  std::string text;        // the URI as given, for messages ("serial:/dev/ttyUSB0@921600")
  std::string path;        // file path or serial device
  int baud = 0;            // serial only
  std::string host;        // udp only: name or numeric address
  std::uint16_t port = 0;  // udp only; 0 (a source only) binds an ephemeral port

  // "serial:/dev/ttyUSB0@921600", normalised (the baud is always written).
  std::string to_string() const;
};

inline constexpr int default_baud = 115200;

// The baud rates a serial URI accepts (those with a termios Bxxx constant), ascending.
const std::vector<int>& supported_baud_rates();

// Parses a source URI (file:, serial:, udp:, stdin). `option` names the command-line option in
// the error, e.g. "--sensor floor:row3=udp:x". Throws common::input_error naming the option and
// the text for an unknown scheme, an empty path, a bad or unsupported baud rate (listing the
// supported ones), or a port outside 0..65535.
device_uri parse_sensor_source(std::string_view text, std::string_view option);

// The same for a sink (file:, serial:, udp:, stdout). A UDP sink needs a port other than 0.
device_uri parse_device_sink(std::string_view text, std::string_view option);

}  // namespace busride::sensors
