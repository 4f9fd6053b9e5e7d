#include "busride/runtime/lockstep.hpp"

#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "busride/common/error.hpp"
#include "busride/runtime/alloc_counter.hpp"

#include "busride/runtime/listener_stepper.hpp"

namespace busride::runtime {
namespace {

using clock = std::chrono::steady_clock;
// Upper bound of one blocking wait: bounds how late a watchdog (child exit) is looked at.
constexpr auto max_block = std::chrono::milliseconds(50);
// How often the orchestrator's watchdog runs while samples keep arriving.
constexpr auto watchdog_period = std::chrono::milliseconds(5);

common::time_ns monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<common::time_ns>(ts.tv_sec) * common::ns_per_second + ts.tv_nsec;
}

std::string milliseconds_text(common::time_ns t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f ms", static_cast<double>(t) / 1e6);
  return buf;
}

// What a component binds the orchestrator's samples to (sender_guard).
const std::string orchestrator_role = "the orchestrator's assignment, grants and run control";

std::string seconds_text(std::chrono::milliseconds d) {
  return std::to_string(d.count() / 1000.0).substr(0, 4) + " s";
}

}  // namespace

// ---------------------------------------------------------------- component side

component_runtime::component_runtime(dds::participant& p, std::string id, std::string kind,
                                     std::string run, timeouts t, pacing pace)
    : p_(p),
      id_(std::move(id)),
      kind_(std::move(kind)),
      run_(std::move(run)),
      group_(run_),
      timeouts_(t),
      pacing_(pace),
      control_(p.create_reader<dds::step_grant>(dds::topic::run_control, dds::qos_kind::control)),
      grant_topic_(pacing_.leads ? dds::topic::lead_grant : dds::topic::step_grant),
      reports_(p.create_writer<dds::step_report>(dds::topic::step_report, dds::qos_kind::control)),
      announcements_(
          p.create_writer<dds::announcement>(dds::topic::announcement, dds::qos_kind::state)),
      assignments_(p.create_reader<dds::scenario_assignment>(dds::topic::scenario_assignment,
                                                             dds::qos_kind::state)),
      guard_(p, run_) {
  if (pacing_.reads_grants)
    grants_.emplace(p.create_reader<dds::step_grant>(grant_topic_, dds::qos_kind::control));
  else
    granted_ = std::numeric_limits<common::step_index>::max();  // its inputs pace it
  grant_synced_ = !pacing_.reads_grants;
  const char* trap = std::getenv("BUSRIDE_ALLOC_TRAP");
  alloc_trap_ = trap && std::atoi(trap) > 0;
  if (alloc_trap_) set_alloc_traps(std::atoi(trap));
  announce("starting");
}

void component_runtime::set_lead(common::step_index steps) {
  if (!pacing_.reads_grants || steps < 0)
    throw std::invalid_argument("set_lead: only a source that reads grants may lead, by >= 0");
  if (granted_ >= 0) granted_ += steps - lead_;
  lead_ = steps;
}

void component_runtime::announce(const std::string& state) {
  dds::announcement a;
  a.component = id_;
  a.run = run_;
  a.kind = kind_;
  a.vendor = dds::to_string(p_.which());
  a.pid = static_cast<std::int64_t>(::getpid());
  a.state = state;
  announcements_.write(a);
}

void component_runtime::report(common::step_index k, dds::step_status status,
                               std::string_view message) {
  // One sample, its strings assigned in place: a report of a step allocates nothing.
  report_.component = id_;
  report_.run = run_;
  report_.step = k;
  report_.status = static_cast<std::int32_t>(status);
  report_.message = message;
  reports_.write(report_);
  last_reported_ = k;
}

dds::scenario_assignment component_runtime::wait_assignment() {
  std::optional<dds::scenario_assignment> found;
  std::vector<dds::scenario_assignment> batch;
  std::vector<std::string> senders;
  const auto deadline = clock::now() + timeouts_.start;
  for (;;) {
    batch.clear();
    senders.clear();
    assignments_.take(batch, &senders);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (batch[i].run != run_) continue;
      guard_.check(orchestrator_role, senders[i], dds::topic::scenario_assignment);
      found = std::move(batch[i]);
    }
    if (found) return *found;
    if (clock::now() > deadline)
      throw run_failure(id_ + ": no scenario assignment for run '" + run_ + "' within " +
                        seconds_text(timeouts_.start) + " (is the orchestrator on domain " +
                        std::to_string(p_.domain_id()) + "?)");
    p_.wait_for_data(max_block * 4);
    p_.take_peer_events();  // nothing to judge before the run is assigned
  }
}

void component_runtime::start(const std::function<bool()>& matched,
                              const std::function<bool()>& inputs_synced,
                              std::function<void()> probe, const grant_policy& policy) {
  policy_ = policy;
  probe_ = std::move(probe);
  warm_ = unchanged_since(p_, last_run_);
  const auto deadline = clock::now() + timeouts_.start;
  auto all_matched = [&] {
    return matched() && control_.matched() >= 1 && (!grants_ || grants_->matched() >= 1) &&
           reports_.matched() >= 1;
  };
  while (!all_matched()) {
    if (clock::now() > deadline)
      throw run_failure(id_ + ": its peers did not all match within " +
                        seconds_text(timeouts_.start));
    p_.wait_until(all_matched, max_block * 4);
  }
  if (warm_) {
    // One round of probes (a peer that is not warm waits for them; they go on until the run
    // starts, as a cold component's do), then ready: nothing to prove (see endpoint_marks).
    probe_if_due();
    announce("ready");
    return;
  }
  for (;;) {
    pump(max_block);
    for (auto& d : drains_) d();
    probe_if_due();
    // Ready once a probe came in on every input and every probe it wrote was acknowledged
    // (dds::participant::writers_in_sync: a step it writes can then no longer be lost for good).
    const bool in_sync = p_.writers_in_sync();
    if (control_synced_ && grant_synced_ && inputs_synced() && in_sync) break;
    if (clock::now() > deadline)
      throw run_failure(id_ + ": no probe came through on " +
                        (!control_synced_   ? std::string("the run-control topic")
                         : !grant_synced_   ? std::string("the grant topic")
                         : !inputs_synced() ? std::string("its inputs")
                                            : std::string("its outputs (not acknowledged)")) +
                        " within " + seconds_text(timeouts_.start));
    p_.wait_for_data(max_block);
  }
  announce("ready");
}

void component_runtime::probe_if_due() {
  const auto now = clock::now();
  if (now - last_probe_ < max_block) return;
  last_probe_ = now;
  // Checked just before the next probes, when the last ones had the longest time to be
  // acknowledged (the check is sticky per writer).
  (void)p_.writers_in_sync();
  if (probe_) probe_();
  report(probe_step, dds::step_status::ok, warm_ ? warm_probe_message : "probe");
}

void component_runtime::take_grants(dds::reader<dds::step_grant>& reader, const char* topic,
                                    bool& probe_seen, bool step_grants) {
  const auto& g = grant_;
  while (reader.take_one(grant_, &grant_sender_)) {
    if (g.run != run_) continue;
    guard_.check(orchestrator_role, grant_sender_, topic);
    if (g.up_to_step == grant_abort) throw run_failure(id_ + ": run aborted by the orchestrator");
    if (g.up_to_step == grant_shutdown)
      shutdown_ = true;
    else if (g.up_to_step == grant_probe)
      probe_seen = true;
    else if (g.up_to_step >= 0) {
      started_ = true;  // the first grant also goes to run control: the run is on
      if (step_grants) granted_ = std::max(granted_, g.up_to_step + lead_);
    }
  }
}

void component_runtime::pump(std::chrono::nanoseconds timeout) {
  (void)timeout;
  take_grants(control_, dds::topic::run_control, control_synced_, false);
  if (grants_) take_grants(*grants_, grant_topic_, grant_synced_, true);
  for (const auto& e : p_.take_peer_events()) {
    if (e.name != participant_name(orchestrator_id, group_)) continue;
    if (e.kind == dds::peer_event_kind::discovered) orchestrator_seen_ = true;
    if (e.kind == dds::peer_event_kind::lost)
      throw run_failure(id_ + ": lost the orchestrator (its lease expired) after step " +
                        std::to_string(last_reported_));
  }
}

void component_runtime::count_tail() {
  if (!tail_counted_) return;
  const auto vendor = thread_vendor_allocations() - vendor_alloc_base_;
  step_allocs_ += thread_allocations() - alloc_base_ - vendor;
  vendor_step_allocs_ += vendor;
  tail_counted_ = false;
}

void component_runtime::step_path_begins() {
  count_tail();
  alloc_base_ = thread_allocations();
  vendor_alloc_base_ = thread_vendor_allocations();
  if (alloc_trap_ && last_reported_ >= alloc_warm_up_steps) arm_alloc_trap(true);
}

void component_runtime::step_path_ends() {
  count_tail();
  arm_alloc_trap(false);  // what the thread does next (the vendor's receive path) is no step's
}

void component_runtime::wait(const std::function<bool()>& pred, const std::string& what) {
  wait(pred, [&what] { return what; });
}

void component_runtime::wait(const std::function<bool()>& pred,
                             const std::function<std::string()>& what) {
  auto idle_deadline = clock::now() + timeouts_.idle;
  for (;;) {
    step_path_begins();
    pump(max_block);
    for (auto& d : drains_) d();
    if (pred()) {
      woke_ = clock::now();
      return;
    }
    check_while_waiting(what);
    step_path_ends();
    if (p_.wait_for_data(granted_ < 0 ? max_block : max_block * 4)) {
      idle_deadline = clock::now() + timeouts_.idle;
    } else if (clock::now() > idle_deadline) {
      throw_idle(what());
    }
  }
}

void component_runtime::check_while_waiting(const std::function<std::string()>& what) {
  if (!started_) probe_if_due();  // downstream may still wait for our probes
  if (shutdown_)
    throw run_failure(id_ + ": the orchestrator ended the run while waiting for " + what());
}

void component_runtime::throw_idle(const std::string& what) const {
  throw run_failure(id_ + ": nothing arrived for " + seconds_text(timeouts_.idle) +
                    " while waiting for " + what);
}

bool component_runtime::poll(const std::function<bool()>& pred) {
  step_path_begins();
  pump(std::chrono::nanoseconds(0));
  for (auto& d : drains_) d();
  if (!pred()) return false;
  woke_ = clock::now();
  return true;
}

void component_runtime::run_steps(common::step_index first, common::step_index last,
                                  const std::function<bool(common::step_index)>& ready,
                                  const std::function<void(common::step_index)>& step,
                                  const std::function<void()>& before_wait,
                                  const std::function<std::string(common::step_index)>& what) {
  auto next = first;
  if (!on_receive_thread_) {
    for (; next <= last; ++next) {
      const auto in = [&] { return ready(next); };
      if (!poll(in)) {
        before_wait();
        wait(in, [&] { return what(next); });
      }
      step(next);
    }
    step_path_ends();
    return;
  }
  listener_stepper stepper(
      p_,
      [&](bool) {
        step_path_begins();
        pump(std::chrono::nanoseconds(0));
        for (auto& d : drains_) d();
        while (next <= last && ready(next)) {
          woke_ = clock::now();
          step(next);
          ++next;
        }
        if (next <= last) {
          check_while_waiting([&] { return what(next); });
          before_wait();
        }
        step_path_ends();
      },
      [&] { return next > last; });
  stepper.run(max_block * 4, timeouts_.idle, [&] { throw_idle(what(next)); });
}

void component_runtime::report_clock(common::time_ns offset_ns, double drift_ppm) {
  char text[64];
  std::snprintf(text, sizeof text, "%lld %.6f", static_cast<long long>(offset_ns), drift_ppm);
  const auto last = last_reported_;
  report(last, dds::step_status::clock, text);
}

void component_runtime::report_progress(const std::string& text) {
  report(last_reported_, dds::step_status::progress, text);
}

void component_runtime::completed(common::step_index k) {
  if (!policy_) return;
  if (woke_ != clock::time_point{})
    work_.add(std::chrono::duration_cast<std::chrono::nanoseconds>(clock::now() - woke_).count());
  if (k >= alloc_warm_up_steps) {
    const auto vendor = thread_vendor_allocations() - vendor_alloc_base_;
    step_allocs_ += thread_allocations() - alloc_base_ - vendor;
    vendor_step_allocs_ += vendor;
    ++steps_counted_;
  }
  // What follows (writes after the report) counts with this step, until the next one starts.
  alloc_base_ = thread_allocations();
  vendor_alloc_base_ = thread_vendor_allocations();
  tail_counted_ = k >= alloc_warm_up_steps;
  // A component that bounds the grant reports as the policy says; one whose progress follows
  // from a component downstream reports only now and then (status, failure messages).
  const bool due = pacing_.slack == 0
                       ? policy_->should_report(k, granted_)
                       : k % std::max<common::step_index>(1, pacing_.report_every) == 0 ||
                             k == policy_->last_step();
  if (due) report(k, dds::step_status::ok, {});
}

void component_runtime::finish(const std::string& message) {
  // The last step's path ended before the end of the run (its figures, the shutdown).
  tail_counted_ = false;
  arm_alloc_trap(false);
  char work[160];
  // With the process's peak resident memory (KiB): a run's memory must not grow with its length.
  rusage usage{};
  const long peak_kib = ::getrusage(RUSAGE_SELF, &usage) == 0 ? usage.ru_maxrss : 0;
  // Then the heap allocations on its steps after warm-up, how many steps that was and those of
  // the vendor's calls (-1 -1 -1: not counted in this build).
  const bool counted = alloc_counting();
  std::snprintf(work, sizeof work, "%.1f %.1f %.1f %llu %ld %lld %lld %lld", work_.quantile_us(0.5),
                work_.quantile_us(0.99), work_.max_us(),
                static_cast<unsigned long long>(work_.count()), peak_kib,
                counted ? static_cast<long long>(step_allocs_) : -1LL,
                counted ? static_cast<long long>(steps_counted_) : -1LL,
                counted ? static_cast<long long>(vendor_step_allocs_) : -1LL);
  report(last_reported_, dds::step_status::work, work);
  report(policy_ ? policy_->last_step() : last_reported_, dds::step_status::finished, message);
  announce("finished");
  wait([&] { return shutdown_; }, "the shutdown grant");
}

void component_runtime::fail(const std::string& message) {
  try {
    report(last_reported_, dds::step_status::failed, message);
    announce("failed");
    reports_.wait_for_acks(std::chrono::milliseconds(500));
  } catch (const std::exception&) {
    // Best effort: the orchestrator also notices the process exit or the lost lease.
  }
}

// ---------------------------------------------------------------- both sides

void sender_guard::check(std::string_view role, std::string_view name, std::string_view sender,
                         std::string_view topic) {
  const auto is = [&](const binding& b) { return b.role == role && b.name == name; };
  if (hint_ >= bound_.size() || !is(bound_[hint_])) {
    hint_ =
        static_cast<std::size_t>(std::find_if(bound_.begin(), bound_.end(), is) - bound_.begin());
    if (hint_ == bound_.size())
      bound_.push_back({std::string(role), std::string(name), std::string(sender)});
  }
  const auto& owner = bound_[hint_].owner;
  if (owner == sender) return;
  const auto what =
      name.empty() ? std::string(role) : std::string(role) + " '" + std::string(name) + "'";
  throw run_failure("run '" + run_ + "': two DDS participants write " + what + " on topic " +
                    std::string(topic) + ": " + describe(owner) + " and " + describe(sender) +
                    ". One of them is not part of this run (an intruder on domain " +
                    std::to_string(p_.domain_id()) +
                    " using this run's id); its samples are refused and the run stops rather "
                    "than mix them");
}

std::string sender_guard::describe(std::string_view sender) const {
  const std::string name = p_.peer_name(std::string(sender));
  return (name.empty() ? std::string("an unnamed participant") : "'" + name + "'") + " (GUID " +
         std::string(sender) + ")";
}

// ---------------------------------------------------------------- orchestrator side

coordinator::coordinator(dds::participant& p, std::string run, std::vector<std::string> components,
                         grant_policy policy, timeouts t)
    : p_(p),
      run_(std::move(run)),
      group_(run_),
      components_(std::move(components)),
      policy_(policy),
      timeouts_(t),
      grants_(p.create_writer<dds::step_grant>(dds::topic::step_grant, dds::qos_kind::control)),
      lead_grants_(
          p.create_writer<dds::step_grant>(dds::topic::lead_grant, dds::qos_kind::control)),
      control_(p.create_writer<dds::step_grant>(dds::topic::run_control, dds::qos_kind::control)),
      reports_(p.create_reader<dds::step_report>(dds::topic::step_report, dds::qos_kind::control)),
      announcements_(
          p.create_reader<dds::announcement>(dds::topic::announcement, dds::qos_kind::state)),
      assignments_(p.create_writer<dds::scenario_assignment>(dds::topic::scenario_assignment,
                                                             dds::qos_kind::state)),
      announce_(p.create_writer<dds::announcement>(dds::topic::announcement, dds::qos_kind::state)),
      guard_(p, run_) {
  for (const auto& c : components_) members_[c];
}

void coordinator::set_pacing(const std::string& component, const pacing& pace) {
  members_.at(component).pace = pace;
}

int coordinator::leading_sources() const {
  return static_cast<int>(std::count_if(members_.begin(), members_.end(), [](const auto& m) {
    return m.second.pace.reads_grants && m.second.pace.leads;
  }));
}

void coordinator::assign(const dds::scenario_assignment& a) {
  assignments_.write(a);
  dds::announcement me;
  me.component = orchestrator_id;
  me.run = run_;
  me.kind = orchestrator_id;
  me.vendor = dds::to_string(p_.which());
  me.pid = static_cast<std::int64_t>(::getpid());
  me.state = "running";
  announce_.write(me);
}

std::string coordinator::where(const std::string& component) const {
  const auto it = members_.find(component);
  const auto done = it == members_.end() ? -1 : it->second.done;
  return "'" + component + "' " +
         (done < 0 ? std::string("before its first step") : "after step " + std::to_string(done));
}

common::step_index coordinator::last_reported(const std::string& component) const {
  return members_.at(component).done;
}

const std::string& coordinator::finish_message(const std::string& component) const {
  return members_.at(component).message;
}

const std::string& coordinator::work_report(const std::string& component) const {
  return members_.at(component).work;
}

const std::string& coordinator::progress_message(const std::string& component) const {
  return members_.at(component).progress;
}

void coordinator::pump(std::chrono::nanoseconds) {
  const auto& r = report_;
  while (reports_.take_one(report_, &sender_)) {
    if (r.run != run_) continue;
    const auto it = members_.find(r.component);
    if (it == members_.end()) continue;
    guard_.check("component", r.component, sender_, dds::topic::step_report);
    auto& m = it->second;
    if (r.step == probe_step && r.status == static_cast<std::int32_t>(dds::step_status::ok)) {
      m.synced = true;
      m.warm = r.message == warm_probe_message;
      continue;
    }
    switch (static_cast<dds::step_status>(r.status)) {
      case dds::step_status::work:
        m.work = r.message;
        continue;
      case dds::step_status::progress:
        m.progress = r.message;
        continue;
      case dds::step_status::clock: {
        long long offset = 0;
        double ppm = 0;
        if (m.clocked && std::sscanf(r.message.c_str(), "%lld %lf", &offset, &ppm) == 2)
          m.clock.emplace(static_cast<common::time_ns>(offset), ppm * 1e-6);
        continue;
      }
      case dds::step_status::failed:
        throw run_failure("component " + where(r.component) + " failed: " + r.message);
      case dds::step_status::finished:
        m.finished = true;
        m.message = r.message;
        [[fallthrough]];
      default:
        m.done = std::max(m.done, r.step);
    }
  }
  const auto& a = announcement_;
  while (announcements_.take_one(announcement_, &sender_)) {
    if (a.run != run_) continue;
    const auto it = members_.find(a.component);
    if (it == members_.end()) continue;
    guard_.check("component", a.component, sender_, dds::topic::announcement);
    it->second.pid = a.pid;
    if (a.state == "ready" || a.state == "running" || a.state == "finished")
      it->second.ready = true;
  }
  for (const auto& e : p_.take_peer_events()) {
    if (e.kind != dds::peer_event_kind::lost) continue;
    const auto suffix = "@" + group_;
    if (e.name.size() <= suffix.size() ||
        e.name.compare(e.name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const auto id = e.name.substr(0, e.name.size() - suffix.size());
    const auto it = members_.find(id);
    if (it != members_.end() && !it->second.finished)
      throw run_failure("component " + where(id) +
                        " was lost: its DDS participant stopped renewing its lease");
  }
}

void coordinator::set_realtime(const realtime_pacing& pacing) {
  if (!(pacing.factor > 0) || pacing.step_ns <= 0)
    throw std::invalid_argument("realtime pacing needs a positive factor and step");
  if (!pacing.clocked_by.empty() && pacing.factor != 1.0)
    throw std::invalid_argument("realtime pacing by live sources runs at factor 1");
  realtime_ = pacing;
  stats_.emplace(pacing.step_ns, pacing.tolerance_ns);
  if (const char* path = std::getenv("BUSRIDE_TRACE_MARKER"); path && *path) {
    trace_marker_.reset(std::fopen(path, "w"));
    if (!trace_marker_)
      throw common::input_error(
          "BUSRIDE_TRACE_MARKER",
          std::string("cannot open '") + path + "' for writing: " + std::strerror(errno));
    std::setvbuf(trace_marker_.get(), nullptr, _IONBF, 0);
  }
  for (const auto& id : pacing.clocked_by) members_.at(id).clocked = true;
}

bool coordinator::clock_known() const {
  if (!realtime_) return false;
  if (!clocked()) return t0_.has_value();
  return std::all_of(members_.begin(), members_.end(),
                     [](const auto& m) { return !m.second.clocked || m.second.clock; });
}

common::step_index coordinator::due_by(common::time_ns now_ns) const {
  if (!clocked()) {
    const auto elapsed = static_cast<long double>(now_ns - *t0_) * realtime_->factor;
    return static_cast<common::step_index>(elapsed / realtime_->step_ns);
  }
  // The step every source has delivered by now (minus the margin).
  auto k = std::numeric_limits<common::step_index>::max();
  for (const auto& [name, m] : members_) {
    if (!m.clocked) continue;
    const auto since = now_ns - realtime_->margin_ns - m.clock->first;
    const auto per_step = static_cast<long double>(realtime_->step_ns) * (1.0L + m.clock->second);
    k = std::min(
        k, since < 0 ? common::step_index{-1} : static_cast<common::step_index>(since / per_step));
  }
  return k;
}

common::time_ns coordinator::due(common::step_index k) const {
  // k·h in integers, then scaled: exact for factor 1.
  const auto t = common::step_time(k, realtime_->step_ns);
  if (clocked()) {
    auto latest = std::numeric_limits<common::time_ns>::min();
    for (const auto& [name, m] : members_)
      if (m.clocked)
        latest = std::max(latest, m.clock->first + t +
                                      static_cast<common::time_ns>(
                                          std::llround(m.clock->second * static_cast<double>(t))));
    return latest + realtime_->margin_ns;
  }
  return *t0_ +
         (realtime_->factor == 1.0
              ? t
              : static_cast<common::time_ns>(static_cast<long double>(t) / realtime_->factor));
}

void coordinator::grant_if_due() {
  common::step_index min_done = policy_.last_step();
  common::step_index completed = policy_.last_step();  // reached by every bounding component
  for (const auto& [name, m] : members_)
    if (m.pace.slack >= 0) {  // the others' progress follows from these
      min_done = std::min(min_done, m.finished ? policy_.last_step() : m.done + m.pace.slack);
      if (m.pace.slack == 0)
        completed = std::min(completed, m.finished ? policy_.last_step() : m.done);
    }
  const auto now = clock::now();
  const auto now_ns = realtime_ ? monotonic_ns() : 0;
  if (completed >= policy_.last_step() && !last_step_completed_) last_step_completed_ = now;
  std::size_t retired = 0;
  while (retired < in_flight_.size() && in_flight_[retired].first <= completed) {
    const auto step = in_flight_[retired].first;
    const auto took =
        std::chrono::duration_cast<std::chrono::nanoseconds>(now - in_flight_[retired].second)
            .count();
    ++retired;
    // In real time the grants before the clock runs on time (step 0's first-touch work, and with
    // live sources the catch-up) are warm-up: their latency is apart from the timed steps'.
    const bool warm_up =
        realtime_ && (timed_ < 0 || (clocked() && (first_timed_ < 0 || step < first_timed_)));
    (warm_up ? warm_up_latency_ : latency_).add(took);
    if (!realtime_) continue;
    if (timed_ < 0) {
      // Step 0 (the initial state, with every component's first-touch costs: discretisations,
      // first writes on each path) and, without live sources, step 1 (every stage's first
      // do_step, granted at once) are done: the clock starts now, with the next step due at once
      // (live sources: the clock is theirs).
      const auto start = clocked() ? 0 : std::min<common::step_index>(1, policy_.last_step());
      if (step < start) continue;  // step 1 is granted below
      if (!clocked()) {
        warm_up_ += step;
        t0_ = now_ns -
              static_cast<common::time_ns>(
                  static_cast<long double>((step + 1) * realtime_->step_ns) / realtime_->factor);
      }
      timed_ = step;
      continue;
    }
    // Every step this grant covered completed now; each one's deadline is the next one's grant.
    for (auto k = timed_ + 1; k <= step; ++k) {
      if (clocked() && (first_timed_ < 0 || k < first_timed_)) {
        ++warm_up_;  // granted while catching up with the sources
        continue;
      }
      const auto late = now_ns - due(k + 1);
      max_lateness_ns_ = std::max(max_lateness_ns_, late);
      const bool overrun = stats_->add(k, now_ns, late);
      if (overrun && trace_marker_) {
        // Times on CLOCK_MONOTONIC (ns), as a trace with trace_clock "mono" stamps its events.
        char line[160];
        const int n = std::snprintf(
            line, sizeof line, "busride overrun step %lld granted %lld due %lld done %lld\n",
            static_cast<long long>(k),
            static_cast<long long>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                       in_flight_[retired - 1].second.time_since_epoch())
                                       .count()),
            static_cast<long long>(due(k + 1)), static_cast<long long>(now_ns));
        if (n > 0) std::fwrite(line, 1, static_cast<std::size_t>(n), trace_marker_.get());
      }
      if (overrun && realtime_->hard)
        throw run_failure("step " + std::to_string(k) + " completed " + milliseconds_text(late) +
                          " after its deadline (--deadline hard, " + "tolerance " +
                          milliseconds_text(realtime_->tolerance_ns) + ")");
    }
    timed_ = step;
  }
  in_flight_.erase(in_flight_.begin(), in_flight_.begin() + static_cast<std::ptrdiff_t>(retired));
  std::optional<common::step_index> next;
  if (realtime_) {
    if (timed_ < 0 || !clock_known()) {
      if (granted_ < 0)
        next = 0;
      else if (!clocked() && timed_ < 0 && granted_ == 0 && completed >= 0 &&
               policy_.last_step() > 0)
        next = 1;  // the first do_step's warm-up, once step 0 is done
    } else {
      // The newest step whose time has come, within the window.
      const auto by_clock = due_by(now_ns);
      const auto by_chain = std::min(min_done + policy_.window(), policy_.last_step());
      const auto target = std::min(by_chain, by_clock);
      // Caught up with the sources: the clock, not the chain, holds the next grant back.
      if (clocked() && first_timed_ < 0 && by_clock < by_chain) first_timed_ = granted_ + 1;
      if (target > granted_) next = target;
    }
  } else {
    next = policy_.next_grant(min_done, granted_);
  }
  if (next) {
    dds::step_grant g;
    g.run = run_;
    g.up_to_step = *next;
    grants_.write(g);
    if (leading_sources() > 0 &&
        (realtime_ || grant_policy::lead_grant_due(*next, lead_granted_, policy_.last_step(),
                                                   lead_grant_stride))) {
      lead_grants_.write(g);
      lead_granted_ = *next;
    }
    if (granted_ < 0) control_.write(g);  // tells every component the run is on (no more probes)
    granted_ = *next;
    in_flight_.emplace_back(*next, clock::now());
  }
}

bool coordinator::idle_wait(std::chrono::nanoseconds timeout) {
  if (realtime_ && timed_ >= 0 && clock_known() && running_ && granted_ < policy_.last_step()) {
    const auto next = due(granted_ + 1);
    const auto now = monotonic_ns();
    if (in_flight_.empty()) {
      // Everything granted is done: nothing is expected until the next step's time, so sleep to
      // it on the absolute clock (bounded, for the watchdog); with spin_ns, to that much before
      // it, then spin (a wake-up from sleep is late by the machine's timer latency).
      const auto until =
          std::min<common::time_ns>(next - realtime_->spin_ns, now + timeout.count());
      timespec ts{static_cast<time_t>(until / common::ns_per_second),
                  static_cast<long>(until % common::ns_per_second)};
      if (until > now)
        while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
        }
      if (realtime_->spin_ns > 0 && until == next - realtime_->spin_ns)
        while (monotonic_ns() < next) {
        }
      return true;  // a clock tick is progress
    }
    // Until the next step's time. One already past (grant_if_due just ran) is held back by the
    // chain, and the report that frees it is data: a wait bounded by it would spin while the run
    // is late (docs/realtime-stalls.md, section 7).
    if (next > now)
      timeout = std::min<std::chrono::nanoseconds>(timeout, std::chrono::nanoseconds(next - now));
  }
  return static_cast<bool>(p_.wait_for_data(timeout));
}

void coordinator::wait(const std::function<bool()>& pred, const std::string& what) {
  auto idle_deadline = clock::now() + timeouts_.idle;
  auto last_watchdog = clock::now() - watchdog_period;
  for (;;) {
    pump(max_block);
    for (auto& d : drains_) d();
    // The watchdog (child exits, signals) costs system calls: at most every
    // watchdog_period while steps flow, and whenever nothing arrived.
    if (watchdog_ && clock::now() - last_watchdog >= watchdog_period) {
      watchdog_();
      last_watchdog = clock::now();
    }
    if (running_) grant_if_due();
    if (pred()) return;
    if (idle_wait(max_block)) {
      idle_deadline = clock::now() + timeouts_.idle;
    } else if (clock::now() > idle_deadline) {
      throw_stalled(what);
    }
  }
}

void coordinator::throw_stalled(const std::string& what) const {
  std::string status;
  for (const auto& [name, m] : members_)
    status += (status.empty() ? "" : ", ") + where(name) + (m.finished ? " (finished)" : "");
  throw run_failure("no progress for " + seconds_text(timeouts_.idle) + " while waiting for " +
                    what + " (" + status + ")");
}

bool coordinator::warm_start() const {
  return warm_ &&
         std::all_of(members_.begin(), members_.end(), [](const auto& m) { return m.second.warm; });
}

void coordinator::wait_ready(const std::function<bool()>& own_matched) {
  // Its own endpoints as the last run left them: its probes go out as ever (a component that is
  // not warm waits for them), and its writers are in sync from then (none matched since).
  warm_ = unchanged_since(p_, last_run_);
  const auto n = static_cast<int>(members_.size());
  const auto leading = leading_sources();
  const auto sources =
      static_cast<int>(std::count_if(members_.begin(), members_.end(),
                                     [](const auto& m) { return m.second.pace.reads_grants; })) -
      leading;
  const auto deadline = clock::now() + timeouts_.start;
  auto all = [&](bool member::*flag) {
    return std::all_of(members_.begin(), members_.end(),
                       [&](const auto& m) { return m.second.*flag; });
  };
  auto last_probe = clock::now() - max_block;
  for (;;) {
    pump(max_block);
    for (auto& d : drains_) d();
    if (watchdog_) watchdog_();
    // Its own probes acknowledged too (dds::participant::writers_in_sync), so no grant can be
    // lost for good.
    if (all(&member::ready) && all(&member::synced) && grants_.matched() >= sources &&
        lead_grants_.matched() >= leading && control_.matched() >= n && reports_.matched() >= n &&
        own_matched() && p_.writers_in_sync())
      return;
    // A probe goes out on a topic only once every reader of it is matched: a reader that
    // matches a writer while a probe is still unacknowledged by the others can strand that probe
    // in Fast DDS 2.9's KEEP_ALL history for the whole run (issue 9; see fast_writer in
    // services/common/dds/src/fastdds_backend.cpp).
    if (clock::now() - last_probe >= max_block) {
      (void)p_.writers_in_sync();  // just before the next probes (see component_runtime)
      dds::step_grant g;
      g.run = run_;
      g.up_to_step = grant_probe;
      if (control_.matched() >= n) control_.write(g);
      if (sources > 0 && grants_.matched() >= sources) grants_.write(g);
      if (leading > 0 && lead_grants_.matched() >= leading) lead_grants_.write(g);
      last_probe = clock::now();
    }
    if (clock::now() > deadline) {
      std::string missing;
      for (const auto& [name, m] : members_)
        if (!m.ready || !m.synced)
          missing += (missing.empty() ? "" : ", ") + name + (m.ready ? " (no probe report)" : "");
      throw run_failure("components not ready within " + seconds_text(timeouts_.start) +
                        (missing.empty() ? std::string(" (the orchestrator's inputs or its "
                                                       "unacknowledged probes not in sync)")
                                         : " (missing: " + missing + ")"));
    }
    p_.wait_for_data(max_block);
  }
}

void coordinator::run() {
  running_ = true;
  const auto all_finished = [&] {
    return std::all_of(members_.begin(), members_.end(),
                       [](const auto& m) { return m.second.finished; });
  };
  const std::string what = "every component to finish";
  if (!steps_on_receive_thread()) {
    wait(all_finished, what);
  } else if (realtime_) {
    // The reports are taken on the receive thread that delivered them (no wake-up of this thread
    // between a step's report and the run seeing it: issue 25), and a grant that is due then goes
    // out from there; this thread sleeps to each step's time on the absolute clock and grants it
    // (spinning the last spin_ns), and runs the watchdog.
    auto last_watchdog = clock::now() - watchdog_period;
    std::atomic<common::time_ns> next_due{-1};
    listener_stepper stepper(
        p_,
        [&](bool owner_tick) {
          pump(max_block);
          for (auto& d : drains_) d();
          if (owner_tick && watchdog_ && clock::now() - last_watchdog >= watchdog_period) {
            watchdog_();
            last_watchdog = clock::now();
          }
          grant_if_due();
          next_due.store(timed_ >= 0 && clock_known() && granted_ < policy_.last_step()
                             ? due(granted_ + 1)
                             : -1);
        },
        all_finished);
    stepper.run(
        watchdog_period, timeouts_.idle, [&] { throw_stalled(what); },
        [&] { return next_due.load(); }, realtime_->spin_ns);
  } else {
    // Grants go out from the receive thread that delivered the report (listener_stepper); the
    // watchdog runs on this thread's ticks.
    listener_stepper stepper(
        p_,
        [&](bool owner_tick) {
          pump(max_block);
          grant_if_due();
          for (auto& d : drains_) d();
          if (owner_tick && watchdog_) watchdog_();
        },
        all_finished);
    stepper.run(watchdog_period, timeouts_.idle, [&] { throw_stalled(what); });
  }
  running_ = false;
}

void coordinator::shutdown(bool wait_for_acks) {
  dds::step_grant g;
  g.run = run_;
  g.up_to_step = grant_shutdown;
  control_.write(g);
  if (wait_for_acks) control_.wait_for_acks(std::chrono::seconds(2));
}

void coordinator::abort() {
  try {
    dds::step_grant g;
    g.run = run_;
    g.up_to_step = grant_abort;
    control_.write(g);
    control_.wait_for_acks(std::chrono::milliseconds(300));
  } catch (const std::exception&) {
    // Best effort: spawned components are also killed through their process group.
  }
}

}  // namespace busride::runtime
