#pragma once
// Where device lines are written: a serial line (raw 8N1), a UDP address, standard output or a
// file. Used by `busride emulate-device` today and meant for the output sink of issue 10
// (`--output-to TOPIC:SEAT=SINK`), so a shaker can be driven at the step rate.
//
// Every write is checked: a write that fails, or cannot complete by its deadline (a pty nobody
// reads, a full pipe), throws std::runtime_error naming the sink and the reason.
#include <memory>
#include <string>
#include <string_view>

#include "busride/common/time.hpp"
#include "busride/sensors/sensor_source.hpp"

namespace busride::sensors {

class line_sink {
 public:
  virtual ~line_sink() = default;
  // Writes `bytes` whole (for UDP: as one datagram), waiting at most until `deadline`
  // (CLOCK_MONOTONIC ns). Throws std::runtime_error naming the sink on failure or timeout.
  virtual void write(std::string_view bytes, common::time_ns deadline) = 0;
  // Closes the device and checks the close (a file on a full disk can fail only here); the
  // destructor closes without checking. Throws std::runtime_error naming the sink.
  virtual void close() {}
  const std::string& name() const { return name_; }

 protected:
  explicit line_sink(std::string name) : name_(std::move(name)) {}

 private:
  std::string name_;
};

// Opens a sink. Throws common::input_error naming the URI when the device or file cannot be
// opened or configured, or the UDP address cannot be resolved.
std::unique_ptr<line_sink> open_line_sink(const device_uri& target);

}  // namespace busride::sensors
