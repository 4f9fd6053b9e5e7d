#include "busride/sensors/csv_line.hpp"

#include <charconv>
#include <cmath>
#include <set>

#include "busride/common/error.hpp"

namespace busride::sensors {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// Splits at `d`; fields are trimmed (a tab delimiter is never trimmed away: see trim_field).
std::vector<std::string_view> split(std::string_view line, char d) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const auto pos = line.find(d, start);
    const auto field = line.substr(start, pos == std::string_view::npos ? pos : pos - start);
    out.push_back(trim(field));
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
  return out;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool parse_double(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

std::string excerpt(std::string_view s) {
  return s.size() <= 24 ? std::string(s) : std::string(s.substr(0, 21)) + "...";
}

}  // namespace

bool is_blank_or_comment(std::string_view line) {
  const auto t = trim(line);
  return t.empty() || t.front() == '#';
}

stream_header parse_stream_header(std::string_view line, const std::string& where) {
  stream_header h;
  line = trim(line);
  h.text = std::string(line);
  h.delimiter = line.find(',') != std::string_view::npos    ? ','
                : line.find(';') != std::string_view::npos  ? ';'
                : line.find('\t') != std::string_view::npos ? '\t'
                                                            : ',';
  const auto fields = split(line, h.delimiter);
  bool all_numbers = true;
  for (const auto f : fields) {
    double v;
    all_numbers = all_numbers && parse_double(f, v);
  }
  if (all_numbers)
    throw common::input_error(where,
                              "the stream starts with data, not a header line naming its "
                              "columns (e.g. 'time_s,row3.floor.acc_z')");
  const std::string first = lower(fields.front());
  h.has_time = first == "time_s" || first == "time" || first == "t";
  std::set<std::string_view> seen;
  for (std::size_t i = h.has_time ? 1 : 0; i < fields.size(); ++i) {
    if (fields[i].empty())
      throw common::input_error(where, "header column " + std::to_string(i + 1) + " has no name");
    if (!seen.insert(fields[i]).second)
      throw common::input_error(where, "header column " + std::to_string(i + 1) + " '" +
                                           std::string(fields[i]) + "' is repeated");
    h.channels.emplace_back(fields[i]);
  }
  if (h.channels.empty())
    throw common::input_error(where, "the header names no channel besides the time column");
  return h;
}

std::string parse_data_row(const stream_header& header, std::string_view line, parsed_row& out) {
  const auto fields = split(trim(line), header.delimiter);
  if (fields.size() != header.fields())
    return std::to_string(fields.size()) + " field" + (fields.size() == 1 ? "" : "s") +
           ", the header has " + std::to_string(header.fields());
  std::size_t i = 0;
  out.time.reset();
  if (header.has_time) {
    common::time_ns t = 0;
    if (!parse_seconds_ns(fields[0], t))
      return "time field '" + excerpt(fields[0]) + "' is not a finite number of seconds";
    out.time = t;
    i = 1;
  }
  out.values.resize(header.channels.size());
  for (std::size_t c = 0; i < fields.size(); ++i, ++c) {
    double v = 0;
    if (!parse_double(fields[i], v))
      return "field " + std::to_string(i + 1) + " '" + excerpt(fields[i]) + "' is not a number";
    if (!std::isfinite(v))
      return "field " + std::to_string(i + 1) + " is " + (std::isnan(v) ? "NaN" : "infinite");
    out.values[c] = v;
  }
  return {};
}

bool parse_seconds_ns(std::string_view s, common::time_ns& out) {
  s = trim(s);
  if (s.find_first_of("eE") != std::string_view::npos) {
    double v = 0;
    if (!parse_double(s, v) || !std::isfinite(v) || std::abs(v) > 9.2e9) return false;
    out = std::llround(v * 1e9);
    return true;
  }
  bool negative = false;
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  const auto dot = s.find('.');
  const std::string_view whole = s.substr(0, dot);
  const std::string_view frac =
      dot == std::string_view::npos ? std::string_view{} : s.substr(dot + 1);
  if (whole.empty() && frac.empty()) return false;
  if (whole.size() > 10) return false;
  std::int64_t w = 0;
  for (char c : whole) {
    if (c < '0' || c > '9') return false;
    w = w * 10 + (c - '0');
  }
  if (w > 9'200'000'000) return false;
  std::int64_t f = 0;
  int digits = 0;
  bool round_up = false;
  for (char c : frac) {
    if (c < '0' || c > '9') return false;
    if (digits < 9) {
      f = f * 10 + (c - '0');
      ++digits;
    } else if (digits == 9) {
      round_up = c >= '5';
      ++digits;
    }
  }
  for (; digits < 9; ++digits) f *= 10;
  const std::int64_t ns = w * common::ns_per_second + f + (round_up ? 1 : 0);
  out = negative ? -ns : ns;
  return true;
}

}  // namespace busride::sensors
