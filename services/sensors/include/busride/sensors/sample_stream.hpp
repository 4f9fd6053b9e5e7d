#pragma once
// A live device stream read line by line (issue 10, docs/hardware-in-the-loop.md): a file, a serial
// line, UDP datagrams or standard input, all behind one interface. The first line names the columns
// (see csv_line.hpp); each later line is one sample: (device time or arrival time, one value per
// channel). Nothing here knows about steps or DDS: the sensor reader component paces and
// resamples on top of it.
//
// Reading never busy-waits: next() blocks in ppoll() until its absolute deadline on
// CLOCK_MONOTONIC. Its three outcomes are distinct and named: a sample, the end of the stream
// (EOF, serial hang-up POLLHUP / EIO / ENXIO) and silence up to the deadline. A garbled line
// (wrong field count, not a number, NaN, too long) never ends the stream: it is counted and
// reported with its line number — for UDP its datagram number and the line within it.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "busride/common/time.hpp"
#include "busride/evaluator/acceleration_csv.hpp"
#include "busride/sensors/csv_line.hpp"
#include "busride/sensors/posix_fd.hpp"
#include "busride/sensors/sensor_source.hpp"

namespace busride::sensors {

// Where a line was in its stream: line is 1-based over every line of a byte stream (the header
// and comments included, as an editor numbers a file); for UDP, datagram is 1-based over the
// datagrams received and line counts within the datagram. datagram 0: not a datagram stream.
struct stream_position {
  std::int64_t line = 0;
  std::int64_t datagram = 0;
  std::string to_string() const;  // "line 12" or "datagram 3 line 2"
};

struct sample_line {
  common::time_ns time = 0;     // device time (time_s column), else the arrival time
  common::time_ns arrival = 0;  // CLOCK_MONOTONIC when the bytes were read
  std::vector<double> values;   // one per channel, in header order
  stream_position where;
};

enum class problem_kind { garbled, dropped };

// One line that did not become a sample: garbled (not a valid row) or dropped (a valid row whose
// device time does not advance, or a partial last line cut off by a hang-up).
struct stream_problem {
  problem_kind kind = problem_kind::garbled;
  stream_position where;
  std::string reason;
  std::string text;  // the line, shortened to 80 bytes
};

struct stream_counters {
  std::int64_t received = 0;  // data lines received (header, blank and comment lines excluded)
  std::int64_t garbled = 0;
  std::int64_t dropped = 0;
  std::int64_t delivered = 0;  // samples returned by next()
  std::int64_t datagrams = 0;  // UDP only
};

enum class read_status { sample, end_of_stream, timeout };
const char* to_string(read_status s);  // "sample", "end of stream", "timeout"

struct read_result {
  read_status status = read_status::timeout;
  sample_line sample;   // status == sample
  std::string message;  // otherwise: what happened, naming the source ("serial:/dev/pts/3@921600:
                        // device hung up after line 212")
};

class sample_stream {
 public:
  virtual ~sample_stream() = default;

  // The next sample, waiting at most until `deadline` (CLOCK_MONOTONIC ns; a past deadline
  // still returns what is already buffered or readable without waiting). Garbled and dropped
  // lines are skipped and recorded. Once end_of_stream is returned it is returned again.
  // Throws common::input_error naming the source and line when the header line is invalid, and
  // std::runtime_error for a read error other than a hang-up.
  read_result next(common::time_ns deadline);

  const std::string& name() const { return name_; }  // the source URI, for messages
  // The header, once received (nullptr before).
  const stream_header* header() const { return header_ ? &*header_ : nullptr; }
  const stream_counters& counters() const { return counters_; }
  // Garbled and dropped lines in order of arrival; the first max_problem_reports are kept (the
  // counters count them all).
  const std::vector<stream_problem>& problems() const { return problems_; }
  static constexpr std::size_t max_problem_reports = 1000;
  // Samples per second over the samples delivered so far, from device time when the stream has
  // a time column, else from arrival times; 0 before two samples.
  double measured_rate_hz() const;
  // Mean bytes per data line (with its line end) so far; 0 before the first.
  double mean_line_bytes() const;

 protected:
  explicit sample_stream(std::string name) : name_(std::move(name)) {}

  struct raw_line {
    std::string text;
    stream_position where;
    common::time_ns arrival = 0;
    bool overlong = false;  // longer than max_line_bytes: text holds its start
  };
  enum class pull_status { line, end_of_stream, timeout };
  // The transport: the next raw line (without its line end) or why there is none by `deadline`.
  // On end_of_stream, `why` says what ended it (EOF, hang-up, errno).
  virtual pull_status pull(common::time_ns deadline, raw_line& out, std::string& why) = 0;
  // Lets a transport count a line it had to discard (a partial line at a hang-up).
  void note_dropped(const stream_position& where, const std::string& reason,
                    const std::string& text);
  stream_counters counters_;

 private:
  void note(problem_kind kind, const stream_position& where, const std::string& reason,
            const std::string& text);

  std::string name_;
  std::optional<stream_header> header_;
  std::optional<std::string> ended_;
  parsed_row row_;
  std::optional<common::time_ns> last_device_time_;
  stream_position last_where_;
  common::time_ns first_time_ = 0, last_time_ = 0;
  std::int64_t data_bytes_ = 0;
  std::vector<stream_problem> problems_;
};

// Opens a source: a file (read to its end), a serial line (raw 8N1 at its baud), a UDP socket
// bound to HOST:PORT, or standard input. Throws common::input_error naming the URI when the file
// or device cannot be opened (ENOENT, ENXIO, EACCES, not a terminal) or the address cannot be
// resolved or bound.
std::unique_ptr<sample_stream> open_sample_stream(const device_uri& source);

// A byte stream on a descriptor already open (a pipe, a pty master, a socket): lines end at
// '\n'. `name` is used in messages; end of stream is EOF, POLLHUP, EIO or ENXIO.
std::unique_ptr<sample_stream> adopt_byte_stream(unique_fd fd, std::string name);

// A recording read by the evaluator's CSV reader (evaluator/acceleration_csv.hpp: the source
// study's export layout, units rows, decimal commas, g) as a stream: a `time_s` column from its
// uniform grid, then its acceleration channels (commas in names become '_'), values exact. Line
// numbers are the file's.
std::unique_ptr<sample_stream> table_stream(const evaluator::acceleration_table& table,
                                            std::string name);

// Opens the source of a sensor: open_sample_stream, except that a file in the source study's
// export layout (as the evaluator's reader recognises it) is read through table_stream.
std::unique_ptr<sample_stream> open_sensor_stream(const device_uri& source);

// The port a UDP stream is bound to (for udp:HOST:0, the ephemeral port); 0 for other streams.
std::uint16_t bound_udp_port(const sample_stream& stream);

// Longest line a byte stream accepts; a longer one is garbled (and skipped to its end).
inline constexpr std::size_t max_line_bytes = 4096;

}  // namespace busride::sensors
