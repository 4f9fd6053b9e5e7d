#include "busride/runtime/listener_stepper.hpp"

#include <cstdlib>
#include <thread>

#include "busride/common/error.hpp"

namespace busride::runtime {

bool steps_on_receive_thread() {
  const char* v = std::getenv("BUSRIDE_STEP_THREAD");
  if (v == nullptr || *v == '\0' || std::string(v) == "receive") return true;
  if (std::string(v) == "own") return false;
  throw common::input_error("BUSRIDE_STEP_THREAD", "is '" + std::string(v) +
                                                       "': expected 'receive' (the default, "
                                                       "steps on the DDS receive thread) or 'own'");
}

struct listener_stepper::shared {
  std::function<void(bool)> pass;
  std::function<bool()> done;
  std::atomic<bool> busy{false};     // a pass is running (the exclusion)
  std::atomic<bool> pending{false};  // a call came: the holder goes round once more
  std::atomic<bool> owner_tick{false};
  std::atomic<bool> closed{false};   // detached: no pass may start any more
  std::atomic<bool> stopped{false};  // done or failed: passes are over
  std::atomic<bool> parked{false};   // the owner waits for a pass to move next_ns (run())
  std::atomic<std::uint64_t> arrivals{0};
  std::mutex m;
  std::condition_variable cv;
  bool finished = false;     // under m
  std::exception_ptr error;  // under m

  void kick() {
    pending.store(true);
    for (;;) {
      if (busy.exchange(true)) return;  // the holder sees `pending` and runs again
      while (!closed.load() && pending.exchange(false)) run_pass();
      busy.store(false);
      // A call that came between the last exchange and the release found us busy: serve it.
      if (closed.load() || !pending.load()) return;
    }
  }

  void run_pass() {
    if (stopped.load()) return;
    bool fin = false;
    std::exception_ptr err;
    try {
      pass(owner_tick.exchange(false));
      fin = done();
    } catch (...) {
      err = std::current_exception();
    }
    if (!fin && !err) {
      if (parked.load()) {
        std::lock_guard lock(m);  // so that the owner cannot miss it between its check and wait
        cv.notify_all();
      }
      return;
    }
    stopped.store(true);
    {
      std::lock_guard lock(m);
      finished = fin;
      error = err;
    }
    cv.notify_all();
  }

  // Runs f in the exclusion (waits for a pass under way: passes are short).
  template <class F>
  void exclusive(F&& f) {
    while (busy.exchange(true)) std::this_thread::yield();
    try {
      f();
    } catch (...) {
      busy.store(false);
      throw;
    }
    busy.store(false);
  }
};

listener_stepper::listener_stepper(dds::participant& p, std::function<void(bool)> pass,
                                   std::function<bool()> done)
    : s_(std::make_shared<shared>()), p_(p) {
  s_->pass = std::move(pass);
  s_->done = std::move(done);
  p_.set_data_hook([s = s_] {
    s->arrivals.fetch_add(1);
    s->kick();
  });
}

listener_stepper::~listener_stepper() {
  s_->closed.store(true);
  p_.set_data_hook({});
  // A hook call that copied the hook before the detach finds `closed` and runs no pass; one
  // inside a pass now ends it before the state the pass refers to goes away.
  while (s_->busy.load()) std::this_thread::yield();
}

void listener_stepper::run(std::chrono::nanoseconds tick, std::chrono::nanoseconds idle,
                           const std::function<void()>& stalled) {
  run(tick, idle, stalled, {}, 0);
}

void listener_stepper::run(std::chrono::nanoseconds tick, std::chrono::nanoseconds idle,
                           const std::function<void()>& stalled,
                           const std::function<std::int64_t()>& next_ns, std::int64_t spin_ns) {
  using clock = std::chrono::steady_clock;
  auto seen = s_->arrivals.load();
  auto idle_deadline = clock::now() + idle;
  for (;;) {
    s_->owner_tick.store(true);
    s_->kick();
    {
      // steady_clock is CLOCK_MONOTONIC: a wait until an absolute time on it sleeps like
      // clock_nanosleep(TIMER_ABSTIME), and still ends at once when the run does.
      const auto now = clock::now();
      auto until = now + tick;
      const std::int64_t due = next_ns ? next_ns() : -1;
      // Its time already past although a pass just ran: the next grant is held back by the chain
      // (a step not yet reported), and the pass of the report that frees it grants it. A wait
      // until that time would return at once, over and over: this thread would spin on
      // SCHED_FIFO while the run is late, taking a CPU from the threads that complete the step
      // (docs/realtime-stalls.md, section 7). So it waits for a pass to move the time on.
      const bool held = due >= 0 && clock::time_point(std::chrono::nanoseconds(due)) <= now;
      const auto wake = clock::time_point(std::chrono::nanoseconds(due - spin_ns));
      const bool to_due = !held && due >= 0 && wake <= until;  // this tick is the next grant's
      if (to_due) until = wake;
      std::unique_lock lock(s_->m);
      if (held) {
        s_->parked.store(true);
        s_->cv.wait_until(lock, until,
                          [&] { return s_->finished || s_->error || next_ns() != due; });
        s_->parked.store(false);
      } else {
        s_->cv.wait_until(lock, until, [&] { return s_->finished || s_->error; });
      }
      if (s_->error) std::rethrow_exception(s_->error);
      if (s_->finished) return;
      lock.unlock();
      if (to_due && spin_ns > 0)
        while (clock::now().time_since_epoch().count() < due) {
        }
    }
    const auto now = clock::now();
    if (const auto a = s_->arrivals.load(); a != seen) {
      seen = a;
      idle_deadline = now + idle;
    } else if (now > idle_deadline) {
      s_->exclusive(stalled);
    }
  }
}

}  // namespace busride::runtime
