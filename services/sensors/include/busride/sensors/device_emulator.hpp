#pragma once
// A device emulator (issue 10, item 5): plays a recording to a device sink at the recording's own
// rate, so a HIL rig can be rehearsed without hardware and tests can feed the readers through a
// real pty or UDP socket. The header line goes first, then one CSV line per sample, each line's
// text exactly as in the file (so a reader parses exactly the recorded numbers).
//
// Pacing uses absolute deadlines t0 + k / rate on CLOCK_MONOTONIC (clock_nanosleep with
// TIMER_ABSTIME), never accumulated relative sleeps: a late line does not delay the later ones.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "busride/common/time.hpp"
#include "busride/sensors/csv_line.hpp"
#include "busride/sensors/device_sink.hpp"

namespace busride::sensors {

// A CSV recording: the first line that is neither blank nor a '#' comment is the header, every
// later data line a sample (csv_line.hpp rules).
struct recording {
  std::string path;
  int header_line = 0;  // 1-based line of the header in the file
  stream_header header;
  std::vector<std::string> lines;      // data lines, verbatim (without line end)
  std::vector<int> line_numbers;       // their 1-based lines in the file
  std::vector<common::time_ns> times;  // device times, when the header has a time column
  // Samples per second from the time column ((n − 1) / (t_last − t_first)); nullopt without one.
  std::optional<double> rate_hz() const;
};

// Reads and checks a recording. Throws common::input_error naming file:line (and the reason)
// when the file is unreadable, has no header, has a garbled line or non-increasing times.
recording read_recording(const std::filesystem::path& path);

struct emulation_options {
  std::optional<double> rate_hz;           // lines per second; default the recording's own rate
  std::int64_t garble_every = 0;           // > 0: every Nth data line is replaced by garbage
  std::optional<std::int64_t> stop_after;  // stop after this many data lines
  std::int64_t lines_per_write = 1;        // data lines per write (per datagram for UDP)
  common::time_ns write_timeout = 5 * common::ns_per_second;  // per write, beyond its deadline
};

struct emulation_report {
  std::int64_t lines = 0;    // data lines written (garbled ones included)
  std::int64_t garbled = 0;  // of which replaced by garbage
  std::int64_t writes = 0;   // write calls (datagrams for UDP), header included
  std::int64_t late = 0;     // writes that started more than one period after their deadline
  double rate_hz = 0;        // the pace used
  common::time_ns elapsed = 0;
};

// The text that replaces a garbled line (never a valid row, never a comment).
std::string garbage_line(std::int64_t data_line);

// Plays `rec` into `sink`. Throws common::input_error when no rate is known (no time column and
// no rate_hz) or an option is out of range; std::runtime_error (naming the sink) when a write
// fails or times out.
emulation_report emulate_device(const recording& rec, line_sink& sink,
                                const emulation_options& options);

}  // namespace busride::sensors
