#include "busride/sensors/device_emulator.hpp"

#include <cerrno>
#include <cmath>
#include <ctime>
#include <fstream>

#include "busride/common/error.hpp"
#include "busride/sensors/posix_fd.hpp"

namespace busride::sensors {

namespace {

void sleep_until(common::time_ns t) {
  const timespec ts{static_cast<time_t>(t / common::ns_per_second),
                    static_cast<long>(t % common::ns_per_second)};
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

std::optional<double> recording::rate_hz() const {
  if (!header.has_time || times.size() < 2 || times.back() <= times.front()) return std::nullopt;
  return static_cast<double>(times.size() - 1) * 1e9 /
         static_cast<double>(times.back() - times.front());
}

recording read_recording(const std::filesystem::path& path) {
  recording rec;
  rec.path = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw common::input_error(rec.path, errno_message("cannot open", errno));
  std::string line;
  int n = 0;
  parsed_row row;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (is_blank_or_comment(line)) continue;
    if (rec.header_line == 0) {
      rec.header = parse_stream_header(line, common::location(rec.path, n));
      rec.header_line = n;
      continue;
    }
    if (const std::string bad = parse_data_row(rec.header, line, row); !bad.empty())
      throw common::input_error(common::location(rec.path, n), bad);
    if (row.time) {
      if (!rec.times.empty() && *row.time <= rec.times.back())
        throw common::input_error(common::location(rec.path, n, 1),
                                  "time does not increase (" +
                                      std::to_string(common::to_seconds(*row.time)) + " s after " +
                                      std::to_string(common::to_seconds(rec.times.back())) + " s)");
      rec.times.push_back(*row.time);
    }
    rec.lines.push_back(line);
    rec.line_numbers.push_back(n);
  }
  if (in.bad()) throw common::input_error(rec.path, errno_message("read failed", errno));
  if (rec.header_line == 0) throw common::input_error(rec.path, "empty: no header line");
  if (rec.lines.empty())
    throw common::input_error(common::location(rec.path, rec.header_line),
                              "no data after the header");
  return rec;
}

std::string garbage_line(std::int64_t data_line) {
  return "garbled!" + std::to_string(data_line) + "~~";
}

emulation_report emulate_device(const recording& rec, line_sink& sink,
                                const emulation_options& options) {
  emulation_report rep;
  const auto own = rec.rate_hz();
  if (options.rate_hz) {
    if (!(*options.rate_hz > 0 && *options.rate_hz <= 1e6))
      throw common::input_error("--rate-hz",
                                "must be in (0, 1e6], got " + std::to_string(*options.rate_hz));
    rep.rate_hz = *options.rate_hz;
  } else if (own) {
    rep.rate_hz = *own;
  } else {
    throw common::input_error(common::location(rec.path, rec.header_line),
                              "no time column (time_s) to take the rate from: give --rate-hz");
  }
  if (options.garble_every < 0)
    throw common::input_error("--garble-every", "must be 0 (none) or positive");
  if (options.lines_per_write < 1) throw common::input_error("--lines-per-write", "must be >= 1");
  if (options.stop_after && *options.stop_after < 0)
    throw common::input_error("--stop-after", "must not be negative");
  const auto total = static_cast<std::int64_t>(rec.lines.size());
  const std::int64_t n = options.stop_after ? std::min(*options.stop_after, total) : total;
  const double period_ns = 1e9 / rep.rate_hz;
  // Deadline of data line k (0-based): t0 + k / rate, computed afresh each time (no accumulation).
  const common::time_ns t0 = monotonic_now();
  auto deadline = [&](std::int64_t k) {
    return t0 + static_cast<common::time_ns>(std::llround(static_cast<double>(k) * period_ns));
  };
  sink.write(rec.header.text + "\n", t0 + options.write_timeout);
  ++rep.writes;
  std::string batch;
  for (std::int64_t k = 0; k < n;) {
    const std::int64_t end = std::min(n, k + options.lines_per_write);
    batch.clear();
    for (std::int64_t j = k; j < end; ++j) {
      const bool garble = options.garble_every > 0 && (j + 1) % options.garble_every == 0;
      batch += garble ? garbage_line(j + 1) : rec.lines[static_cast<std::size_t>(j)];
      batch += '\n';
      rep.garbled += garble ? 1 : 0;
    }
    const common::time_ns due = deadline(end - 1);
    sleep_until(due);
    if (monotonic_now() - due > static_cast<common::time_ns>(period_ns)) ++rep.late;
    sink.write(batch, due + options.write_timeout);
    ++rep.writes;
    rep.lines += end - k;
    k = end;
  }
  rep.elapsed = monotonic_now() - t0;
  return rep;
}

}  // namespace busride::sensors
