#include "busride/sensors/live_input.hpp"

#include <chrono>

namespace busride::sensors {
namespace {

// How long one read blocks: bounds how late the reader notices that it is to stop.
constexpr common::time_ns read_period = 50'000'000;

std::chrono::steady_clock::time_point steady_at(common::time_ns monotonic) {
  // steady_clock is CLOCK_MONOTONIC on Linux (libstdc++): the same time base as the streams.
  return std::chrono::steady_clock::time_point(std::chrono::nanoseconds(monotonic));
}

}  // namespace

live_input::live_input(std::unique_ptr<sample_stream> stream, live_input_options options)
    : stream_(std::move(stream)), name_(stream_->name()), options_(options) {
  reader_ = std::thread([this] { read_loop(); });
}

live_input::~live_input() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  reader_.join();
}

void live_input::read_loop() {
  for (;;) {
    read_result r;
    std::string failure;
    try {
      r = stream_->next(monotonic_now() + read_period);
    } catch (const std::exception& e) {
      failure = e.what();
    }
    std::unique_lock lock(mutex_);
    if (!status_.header && stream_->header()) status_.header = *stream_->header();
    status_.counters = stream_->counters();
    const auto& problems = stream_->problems();
    for (std::size_t i = status_.problems.size(); i < problems.size() && i < max_problems_kept; ++i)
      status_.problems.push_back(problems[i]);
    status_.measured_rate_hz = stream_->measured_rate_hz();
    if (!failure.empty() || r.status == read_status::end_of_stream) {
      status_.ended = true;
      status_.end_message = failure.empty() ? r.message : failure;
      changed_.notify_all();
      return;
    }
    if (r.status == read_status::sample) {
      changed_.wait(lock, [&] { return stop_ || buffer_.size() < options_.buffer_samples; });
      buffer_.push_back(std::move(r.sample));
      status_.buffered = buffer_.size();
    }
    changed_.notify_all();
    if (stop_) return;
  }
}

live_input::outcome live_input::next(common::time_ns deadline, sample_line& out) {
  std::unique_lock lock(mutex_);
  changed_.wait_until(lock, steady_at(deadline), [&] { return !buffer_.empty() || status_.ended; });
  if (!buffer_.empty()) {
    out = std::move(buffer_.front());
    buffer_.pop_front();
    status_.buffered = buffer_.size();
    lock.unlock();
    changed_.notify_all();  // room for the reader
    return outcome::sample;
  }
  return status_.ended ? outcome::ended : outcome::timeout;
}

bool live_input::has_sample() const {
  std::lock_guard lock(mutex_);
  return !buffer_.empty();
}

std::int64_t live_input::problem_count() const {
  std::lock_guard lock(mutex_);
  return status_.counters.garbled + status_.counters.dropped;
}

live_input_status live_input::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

}  // namespace busride::sensors
