#pragma once
// A live source read on its own thread into a bounded jitter buffer (issue 10): the device is
// drained as its lines arrive, so each sample carries its true arrival time and a UDP socket or a
// pty never overflows while the run is busy; the run takes samples from the buffer. When the
// buffer is full the reader stops reading (the kernel and the device hold the rest): a sample is
// never dropped for want of room, so a run that waits sees every sample an offline replay sees.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "busride/sensors/sample_stream.hpp"

namespace busride::sensors {

struct live_input_options {
  std::size_t buffer_samples = 65536;  // jitter buffer bound
};

// What the reader saw so far, copied out under the lock.
struct live_input_status {
  std::optional<stream_header> header;
  stream_counters counters;
  std::vector<stream_problem> problems;  // the first few
  double measured_rate_hz = 0;
  bool ended = false;       // end of stream or a read error: nothing more will come
  std::string end_message;  // what ended it, naming the source
  std::size_t buffered = 0;
};

class live_input {
 public:
  // Starts reading `stream` on a thread of its own.
  explicit live_input(std::unique_ptr<sample_stream> stream, live_input_options options = {});
  ~live_input();  // stops the reader (within its poll period) and joins it
  live_input(const live_input&) = delete;
  live_input& operator=(const live_input&) = delete;

  enum class outcome { sample, timeout, ended };
  // The next sample, waiting until `deadline` (CLOCK_MONOTONIC ns) at most.
  outcome next(common::time_ns deadline, sample_line& out);
  // Whether a sample is buffered now.
  bool has_sample() const;
  live_input_status status() const;
  // Garbled plus dropped lines so far: cheap, for a per-step check (status() copies).
  std::int64_t problem_count() const;
  const std::string& name() const { return name_; }

  static constexpr std::size_t max_problems_kept = 16;

 private:
  void read_loop();

  std::unique_ptr<sample_stream> stream_;
  std::string name_;
  live_input_options options_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<sample_line> buffer_;
  live_input_status status_;
  bool stop_ = false;
  std::thread reader_;
};

}  // namespace busride::sensors
