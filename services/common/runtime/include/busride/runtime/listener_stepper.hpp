#pragma once
// Steps taken on the DDS thread that delivered their input (issue 9).
//
// A strict lockstep step is a chain of hand-overs (grant → vehicle → occupant → report → grant).
// Waiting for data on a thread of our own costs every hand-over a second wake-up: the vendor's
// receive thread takes the datagram and then has to wake ours (about 22 µs of a 48 µs hand-over
// on the 2-CPU test machine). A listener_stepper instead runs the owner's pass (take what came,
// step as far as it allows, write) from the participant's data hook, on the receive thread,
// and its owner's thread only ticks: it runs a pass of its own now and then (so nothing depends
// on a hook call) and watches for the end, a failure or a stall.
//
// One pass at a time, whichever thread calls: a call that finds a pass running leaves a mark,
// and the running pass goes round once more. So a pass never runs concurrently with another
// and never re-enters (a write inside a pass may deliver locally and call the hook). Writes in a
// pass must not block for long: a blocked receive thread cannot process the acknowledgements
// that would free it (the Cyclone backend queues a write that finds its writer at its
// writer-history high mark instead of blocking inside a listener: write_queue).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "busride/dds/transport.hpp"

namespace busride::runtime {

// Whether steps run on the DDS receive thread (the default) or on the component's own thread:
// BUSRIDE_STEP_THREAD=own selects the latter (a baseline for bench_chain, or a fallback).
bool steps_on_receive_thread();

class listener_stepper {
 public:
  // pass(owner_tick) takes, steps and writes, and throws to end the run; owner_tick is true on
  // the owner's own periodic pass. done() is asked after every pass, in the same exclusion.
  listener_stepper(dds::participant& p, std::function<void(bool owner_tick)> pass,
                   std::function<bool()> done);
  ~listener_stepper();  // detaches from the participant and waits out a pass under way
  listener_stepper(const listener_stepper&) = delete;
  listener_stepper& operator=(const listener_stepper&) = delete;

  // Ticks every `tick` until done() is true, and rethrows what a pass threw. `stalled()` runs
  // (in the exclusion) when no data arrived for `idle`: it throws, naming what was awaited.
  void run(std::chrono::nanoseconds tick, std::chrono::nanoseconds idle,
           const std::function<void()>& stalled);
  // The same, but each owner tick is also due at `next_ns()` (CLOCK_MONOTONIC ns, read after
  // every pass; < 0: none) when that comes before `tick`: it sleeps to spin_ns before it on the
  // absolute clock and busy-waits the rest (a real-time run's next grant; issue 25). A due time
  // that an owner pass has not moved on (the step before it is not done) waits for the next pass
  // data calls for, or `tick`, never in a loop. Passes that data calls for still run on the
  // receive thread at once.
  void run(std::chrono::nanoseconds tick, std::chrono::nanoseconds idle,
           const std::function<void()>& stalled, const std::function<std::int64_t()>& next_ns,
           std::int64_t spin_ns);

 private:
  struct shared;
  std::shared_ptr<shared> s_;
  dds::participant& p_;
};

}  // namespace busride::runtime
