// `busride emulate-device --from FILE --to serial:PTY|udp:HOST:PORT|stdout`: plays a recording
// to a device target at its own rate, so a HIL rig (or a test) can be rehearsed without hardware.
// See busride/sensors/device_emulator.hpp for the pacing and the garbling.
#include <fmt/format.h>

#include <csignal>
#include <iostream>
#include <optional>

#include "busride/common/error.hpp"
#include "busride/sensors/device_emulator.hpp"
#include "busride/sensors/sensor_source.hpp"
#include "cli/command.hpp"

namespace busride::cli {
namespace {

struct emulate_args {
  std::string from;
  std::string to;
  std::optional<double> rate_hz;
  std::int64_t garble_every = 0;
  std::optional<std::int64_t> stop_after;
  std::int64_t lines_per_write = 1;
  double write_timeout_s = 5.0;
  bool quiet = false;
};

int run_emulate(const emulate_args& a) {
  // A reader that goes away must give a write error (EPIPE), not kill us silently.
  std::signal(SIGPIPE, SIG_IGN);
  const auto target = sensors::parse_device_sink(a.to, "--to");
  const auto rec = sensors::read_recording(a.from);
  sensors::emulation_options opt;
  opt.rate_hz = a.rate_hz;
  opt.garble_every = a.garble_every;
  opt.stop_after = a.stop_after;
  opt.lines_per_write = a.lines_per_write;
  if (!(a.write_timeout_s > 0 && a.write_timeout_s <= 3600))
    throw common::input_error("--write-timeout-s", "must be in (0, 3600] s");
  opt.write_timeout = common::seconds_to_ns(a.write_timeout_s);
  auto sink = sensors::open_line_sink(target);
  const auto rep = sensors::emulate_device(rec, *sink, opt);
  if (!a.quiet)
    std::cerr << fmt::format(
        "emulate-device: {} lines ({} garbled) from {} to {} at {:.6g} Hz in {:.3f} s, {} "
        "write{} late by more than one period\n",
        rep.lines, rep.garbled, rec.path, sink->name(), rep.rate_hz,
        common::to_seconds(rep.elapsed), rep.late, rep.late == 1 ? "" : "s");
  return exit_ok;
}

const registration reg{
    "emulate-device", "play a recording to a serial line, UDP or stdout at its own rate",
    [](CLI::App& sub) -> runner {
      auto args = std::make_shared<emulate_args>();
      sub.add_option("--from", args->from, "CSV recording: a header line, then one row per sample")
          ->required();
      sub.add_option("--to", args->to,
                     "serial:DEVICE[@BAUD] (e.g. a pty from socat), udp:HOST:PORT, stdout or "
                     "file:PATH")
          ->required();
      sub.add_option("--rate-hz", args->rate_hz,
                     "lines per second; default the recording's rate from its time_s column");
      sub.add_option("--garble-every", args->garble_every,
                     "replace every Nth data line by garbage (0: none)");
      sub.add_option("--stop-after", args->stop_after, "stop after N data lines");
      sub.add_option("--lines-per-write", args->lines_per_write,
                     "data lines per write (per datagram for UDP); default 1");
      sub.add_option("--write-timeout-s", args->write_timeout_s,
                     "a write that cannot complete this long after its deadline fails (default 5)");
      sub.add_flag("--quiet", args->quiet, "no summary on stderr");
      return [args] { return run_emulate(*args); };
    },
    "busride simulate --seats row3 --duration-s 1 --out h.csv && busride emulate-device --from "
    "h.csv --to stdout --stop-after 100"};

}  // namespace
}  // namespace busride::cli
