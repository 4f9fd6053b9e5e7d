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
  std::atomic<std::uint64_t> arrivals{0};
  std::atomic<bool> owner_waits{false};  // for the next pass (its due time has passed)
  std::mutex m;
  std::condition_variable cv;
  bool finished = false;     // under m
  std::exception_ptr error;  // under m
  std::uint64_t passes = 0;  // under m: passes ended while owner_waits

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
      if (owner_waits.load()) {
        {
          std::lock_guard lock(m);
          ++passes;
        }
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
      auto until = clock::now() + tick;
      const std::int64_t due = next_ns ? next_ns() : -1;
      const auto wake = clock::time_point(std::chrono::nanoseconds(due - spin_ns));
      const bool to_due = due >= 0 && wake <= until;  // this tick is the next grant's
      // Due already, after the pass above: what holds it back (a component not done with the
      // step before) ends with data, on a receive thread's pass, which then serves it. Wait for
      // that pass, not in a loop at once: at a real-time priority that loop took a whole CPU from
      // the late component for as long as it was late (docs/realtime-stalls.md §6).
      const bool overdue = to_due && clock::now().time_since_epoch().count() >= due;
      if (to_due && !overdue) until = wake;
      std::unique_lock lock(s_->m);
      if (overdue) {
        const auto seen_passes = s_->passes;
        s_->owner_waits.store(true);
        // A pass that ended since next_ns() was read has changed it: no wait then.
        if (next_ns() == due)
          s_->cv.wait_until(lock, until,
                            [&] { return s_->finished || s_->error || s_->passes != seen_passes; });
        s_->owner_waits.store(false);
      } else {
        s_->cv.wait_until(lock, until, [&] { return s_->finished || s_->error; });
      }
      if (s_->error) std::rethrow_exception(s_->error);
      if (s_->finished) return;
      lock.unlock();
      if (to_due && !overdue && spin_ns > 0)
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
