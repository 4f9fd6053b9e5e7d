#pragma once
// One line of a device stream (docs/hardware-in-the-loop.md#stream-format): a header line naming
// the columns, then one CSV row per sample — the same text a file holds, so a recording, a serial
// line and a UDP datagram are read by the same rules:
//  - delimiter ',' (';' or tab when the header uses them, never mixed); spaces around fields and
//    a trailing '\r' are ignored; blank lines and lines starting with '#' are not data;
//  - a first header column `time_s` (or `time`, `t`) is the device time in seconds, kept exactly
//    as integer nanoseconds (decimal digits beyond the ninth are rounded); without it the stream
//    has channels only and its reader stamps samples with their arrival time;
//  - every row has as many fields as the header; every value is a finite number.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "busride/common/time.hpp"

namespace busride::sensors {

struct stream_header {
  std::string text;  // the header line as received (without the line end)
  char delimiter = ',';
  bool has_time = false;              // first column is the device time in s
  std::vector<std::string> channels;  // the other columns, in order
  std::size_t fields() const { return channels.size() + (has_time ? 1 : 0); }
};

// True for a line that carries nothing: empty, only spaces, or a '#' comment.
bool is_blank_or_comment(std::string_view line);

// Parses a header line. Throws common::input_error at `where` when a column name is empty or
// repeated, when there is no channel, or when every field is a number (a stream without header).
stream_header parse_stream_header(std::string_view line, const std::string& where);

struct parsed_row {
  std::optional<common::time_ns> time;  // device time, when the header has a time column
  std::vector<double> values;           // one per channel
};

// Parses a data row into `out`. Returns an empty string on success, else why the line is
// garbled ("3 fields, the header has 4", "field 2 'abc' is not a number", "field 3 is NaN").
std::string parse_data_row(const stream_header& header, std::string_view line, parsed_row& out);

// Seconds written in decimal ("12.000125", "-1", "1e-3") to integer ns. False when not a finite
// number or beyond ±9.2e9 s. Without an exponent the conversion is exact to the ninth decimal.
bool parse_seconds_ns(std::string_view text, common::time_ns& out);

}  // namespace busride::sensors
