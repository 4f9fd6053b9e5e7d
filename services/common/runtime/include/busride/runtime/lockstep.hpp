#pragma once
// The lockstep runtime (docs/time-and-lockstep.md) on the DDS transport: the orchestrator side
// (coordinator) grants steps and collects step reports; the component side (component_runtime)
// waits for its grant and its step-indexed inputs, reports steps, announces itself. Generic: the
// samples it moves for the caller are opaque apart from (run, k) and an instance key.
//
//   component:  rt.wait_assignment(); rt.start(matched);
//               for k: rt.wait([&]{ return rt.granted() >= k && inputs.has(k); }, "...");
//                      ...compute, publish step k...; rt.completed(k);
//               rt.finish();
//   orchestrator: co.assign(a); co.wait_ready(matched); co.run(); ...collect...; co.shutdown();
//
// Pacing (what a step costs in messages). Only sources — components without step inputs, such as
// the road or a sensor — read step grants: every other component advances when its inputs for
// the step are in, which is only after its sources were granted that step, so it never publishes
// beyond the grant. Likewise only the components whose progress bounds everyone's — the end of
// the chain — report every step; a component upstream of them reports at a coarse stride (for
// status and failure messages) and never holds the grant back, because the component it feeds
// cannot be ahead of it. Probes, shutdown and abort travel on a run-control topic everyone reads.
#include <chrono>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "busride/common/time.hpp"
#include "busride/dds/transport.hpp"
#include "busride/runtime/grant_policy.hpp"
#include "busride/runtime/listener_stepper.hpp"
#include "busride/runtime/realtime.hpp"
#include "busride/runtime/realtime_stats.hpp"
#include "busride/runtime/step_inbox.hpp"
#include "busride/runtime/step_latency.hpp"

namespace busride::runtime {

// Reserved values of step_grant::up_to_step.
inline constexpr common::step_index grant_shutdown = -1;  // run complete: exit cleanly
inline constexpr common::step_index grant_abort = -2;     // run failed elsewhere: exit now
inline constexpr common::step_index grant_probe = -3;     // proves the grant path (see below)

// Path sync before the start. Matching is not enough: a Fast DDS writer's first samples can be
// dropped by a Cyclone reader for a while after both sides saw the match (transport.hpp). So
// before announcing "ready" a component repeats probes — a sample of step probe_step on each of
// its data writers and a report of step probe_step — until it has received a probe on each of
// its inputs and a probe grant; it keeps probing until the first real grant. The orchestrator
// repeats probe grants until every component is ready and each one's probe report arrived.

// Warm starts (issue 32). A process of a warm pool keeps its readers and writers from run to
// run (dds::participant::keep_endpoints). When a run starts on the very endpoints and matches
// its participant had at the end of its last run — none made, none matched or unmatched since —
// every path it uses was proven then and has stayed reliable: it writes one round of probes (for
// a peer that is not warm) and is ready, without waiting for probes to come through.
struct endpoint_marks {
  std::uint64_t created = 0;  // dds::participant::endpoints_created
  std::uint64_t matches = 0;  // dds::participant::match_changes
  bool operator==(const endpoint_marks&) const = default;
};
inline endpoint_marks marks_of(const dds::participant& p) {
  return {p.endpoints_created(), p.match_changes()};
}
// Whether `p` is as its last run left it (`last_run`: its marks then; none: no run before).
inline bool unchanged_since(const dds::participant& p,
                            const std::optional<endpoint_marks>& last_run) {
  return last_run && marks_of(p) == *last_run;
}

// A run cannot go on: a component failed or vanished, the orchestrator aborted, a wait timed out.
class run_failure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The DDS participant name of a component of a run: peer events (lost leases) are matched on it,
// so a run never mistakes another run's "vehicle" for its own, even on a shared domain.
inline std::string participant_name(const std::string& component, const std::string& run) {
  return component + "@" + run;
}
inline constexpr const char* orchestrator_id = "orchestrator";

// How one component takes part in the lockstep (see "Pacing" above).
struct pacing {
  bool reads_grants = true;  // a source: waits for step grants (else paced by its inputs)
  // A source that leads the grant (set_lead, by at least 2 · lead_grant_stride): it reads the
  // lead-grant topic, which carries only every lead_grant_stride-th grant, so it does not wake
  // (nor take CPU from the components on the critical path) at every strict step.
  bool leads = false;
  // How far its reported step may lag the grant before it holds the grant back; < 0: never (its
  // progress is implied by a component downstream).
  common::step_index slack = 0;
  // Report every this many steps when it does not bound the grant (slack != 0).
  common::step_index report_every = 64;
};

// How often a leading source hears of the grant, outside real time (there: every grant).
inline constexpr common::step_index lead_grant_stride = 16;

// Wall-clock pacing of the grants (issue 10, DCP's soft / hard real-time classes): step k is
// granted no earlier than t0 + k·h / factor on CLOCK_MONOTONIC; its deadline is the grant time of
// step k + 1. Step 0, the initial state, is granted at once and carries the components' first-
// touch costs (discretisations, the first sample on every path); step 1, every stage's first
// do_step, which has first-touch costs of its own (measured 1.3 ms on a co-located host, against
// ~20 µs for a later step), is granted as soon as step 0 is done. Both are warm-up, not timed: t0
// is set so that step 2 is due when step 1 has completed. A step completed later than its
// deadline plus the tolerance is an overrun: counted (soft) or the end of the run (hard).
//
// With live sources (issue 25) the clock is theirs instead: each one reports when its sample at
// device time t arrives (step_status::clock, component_runtime::report_clock), and step k is
// granted once every source's sample k·h has arrived, plus `margin_ns`. Step 0 goes at once; the
// steps granted before the run has caught up with its sources (it starts behind them: they send
// while it gets ready) are warm-up, not timed: the lateness counts from the first step granted
// on the sources' time.
struct realtime_pacing {
  double factor = 0;  // > 0: on; 0: as fast as the components go
  common::time_ns step_ns = 0;
  bool hard = false;
  common::time_ns tolerance_ns = 0;
  std::vector<std::string> clocked_by;  // live sources whose clocks pace the run (factor 1)
  common::time_ns margin_ns = 2'000'000;
  common::time_ns spin_ns = 0;  // > 0: busy-wait the last spin_ns before each grant
};

struct timeouts {
  std::chrono::milliseconds start{30000};  // assignment, matching, readiness
  std::chrono::milliseconds idle{30000};   // no progress at all while waiting for a step
};

// One participant per role (issue 14). Every sample names its run, and anyone on the domain can
// write that name: an intruder, or a second run started with the same run id. What it cannot
// forge is the participant its samples come from (the writer's GUID prefix). So each role of a
// run — a seat of a data topic, a component's reports, the orchestrator's grants — belongs to the
// first participant seen speaking for it, and a sample for that role from any other participant
// ends the run with a run_failure naming both. Since every component proves its data path with
// probe samples before the first step, the run's own writer has spoken for its roles before any
// step is computed: an intruder's sample is then refused with an error, whether it comes before,
// with or after the genuine one — never filed, consumed or mixed in silently.
class sender_guard {
 public:
  sender_guard(const dds::participant& p, std::string run) : p_(p), run_(std::move(run)) {}
  // Binds `role` to `sender` (a GUID prefix from dds::reader::take) on first sight; throws
  // run_failure when another participant already holds it. `topic` is for the message.
  void check(std::string_view role, std::string_view sender, std::string_view topic) {
    check(role, {}, sender, topic);
  }
  // The same for the role "ROLE 'NAME'" (a seat, a component), built only for the message: a
  // check of a role already bound allocates nothing (issue 25).
  void check(std::string_view role, std::string_view name, std::string_view sender,
             std::string_view topic);

 private:
  struct binding {
    std::string role, name, owner;  // owner: the GUID prefix
  };
  std::string describe(std::string_view sender) const;
  const dds::participant& p_;
  std::string run_;
  std::vector<binding> bound_;
  std::size_t hint_ = 0;  // the binding found last
};

// A typed subscription of one run: every sample taken is filed into a step_inbox — by
// (key(sample), sample.k), or, for a sample that carries several seats, by a filer that puts one
// value per seat (component/seat_samples.hpp); samples of other runs are dropped.
template <class T, class V = T>
class subscription {
 public:
  using key_fn = std::function<std::string(const T&)>;
  using file_fn = std::function<void(T&, step_inbox<V>&)>;
  subscription(dds::participant& p, const std::string& topic, std::string run,
               key_fn key) requires std::is_same_v<T, V>
      : subscription(p, topic, std::move(run),
                     file_fn([key = std::move(key)](T& s, step_inbox<V>& in) {
                       in.put(key(s), s.k, s);
                     })) {}
  subscription(dds::participant& p, const std::string& topic, std::string run, file_fn file)
      : reader_(p.create_reader<T>(topic, dds::qos_kind::data)),
        run_(std::move(run)),
        topic_(topic),
        file_(std::move(file)),
        guard_(p, run_) {}
  // Files what arrived. Each seat of a batched topic (the whole topic for one without seats) has
  // one writer for the run (sender_guard): another participant's sample throws run_failure.
  // One sample at a time, into the same sample: nothing is allocated once it has its size.
  void drain() {
    auto& s = sample_;
    while (reader_.take_one(s, &sender_)) {
      if (s.run != run_) continue;
      if constexpr (requires { s.seat.front().size(); }) {
        for (const auto& seat : s.seat) guard_.check("seat", seat, sender_, topic_);
      } else {
        guard_.check("the topic", sender_, topic_);
      }
      file_(s, inbox_);
    }
  }
  step_inbox<V>& inbox() { return inbox_; }
  const step_inbox<V>& inbox() const { return inbox_; }
  int matched() const { return reader_.matched(); }

 private:
  dds::reader<T> reader_;
  std::string run_, topic_;
  file_fn file_;
  sender_guard guard_;
  step_inbox<V> inbox_;
  T sample_;            // every sample is taken into this one ...
  std::string sender_;  // ... and its writer's GUID prefix into this
};

class component_runtime {
 public:
  component_runtime(dds::participant& p, std::string id, std::string kind, std::string run,
                    timeouts t = {}, pacing pace = {});
  const std::string& id() const { return id_; }
  const std::string& run() const { return run_; }
  // The participant-name group of the orchestrator whose lease it watches: the run (default), or
  // the pool a pooled component serves run after run (its participants named "<id>@<pool>").
  void set_participant_group(std::string group) { group_ = std::move(group); }
  // Whether it serves a pool (its participant group is not its run).
  bool pooled() const { return group_ != run_; }
  // The participant's marks at the end of its last completed run (see endpoint_marks): start()
  // is then warm if nothing changed since.
  void set_last_run(endpoint_marks marks) { last_run_ = marks; }
  // Whether start() found the endpoints of the last run unchanged (and so did not wait for probes).
  bool warm() const { return warm_; }
  // Steps on this component's own thread, whatever BUSRIDE_STEP_THREAD says: a component in the
  // orchestrator's process (`run --colocate-in orchestrator`), whose inputs the vendor delivers
  // inside the orchestrator's writes, must not step in there (steps_on_receive_thread).
  void set_steps_on_own_thread() { on_receive_thread_ = false; }

  // The scenario assignment of this run (TRANSIENT_LOCAL: it may have been published earlier).
  dds::scenario_assignment wait_assignment();
  // Called on every wake-up before predicates are evaluated (drain the subscriptions here).
  void add_drain(std::function<void()> drain) { drains_.push_back(std::move(drain)); }
  // Waits until matched() holds and the orchestrator's grant writer and report reader are
  // matched, then announces "ready". The policy decides which steps are reported.
  // `probe` writes one probe sample (k = probe_step) on each data writer; `inputs_synced` says
  // whether a probe arrived on every input (key) the component needs.
  void start(const std::function<bool()>& matched, const std::function<bool()>& inputs_synced,
             std::function<void()> probe, const grant_policy& policy);

  // Blocks until pred() holds. Throws run_failure on an abort grant, a failed or lost
  // orchestrator, or `timeouts.idle` without any sample; `what` names what is awaited.
  void wait(const std::function<bool()>& pred, const std::string& what);
  // The same, with `what` built only when a message needs it (a step's wait allocates nothing).
  void wait(const std::function<bool()>& pred, const std::function<std::string()>& what);
  // Steps first..last in order (a component's own steps, or its batches of steps): step(k) runs
  // once ready(k) holds (k's inputs are in and within the grant); before_wait() runs whenever the
  // next step is not ready (write a part-filled batch); what(k) names k's inputs for messages. The
  // steps run on the DDS receive thread that delivered the last input (listener_stepper), or on
  // this thread with BUSRIDE_STEP_THREAD=own; the failures are those of wait().
  void run_steps(common::step_index first, common::step_index last,
                 const std::function<bool(common::step_index)>& ready,
                 const std::function<void(common::step_index)>& step,
                 const std::function<void()>& before_wait,
                 const std::function<std::string(common::step_index)>& what);
  // The last step it may publish: the grant plus its lead; unbounded for a component paced by
  // its inputs.
  common::step_index granted() const { return granted_; }
  // A source whose samples depend on nothing but the scenario (a simulated road) may publish
  // `steps` beyond the grant: its samples are then in before the grant reaches the component
  // they feed, which reads the grant itself, so a strict step starts there (one hop less) while
  // nothing stateful runs ahead of the grant. Not for anything paced by a device or the clock.
  void set_lead(common::step_index steps);  // a source with pacing.leads: >= 2 · stride
  // A live source's clock (see realtime_pacing): its sample at device time t arrives at
  // offset_ns + t·(1 + drift_ppm·1e-6) on CLOCK_MONOTONIC.
  void report_clock(common::time_ns offset_ns, double drift_ppm);
  // A live source's figures so far (free text; the orchestrator keeps the last one: see
  // coordinator::progress_message).
  void report_progress(const std::string& text);
  // Step k is published: report it when the policy says so.
  void completed(common::step_index k);
  // Reports its step work latency (from a wait() that let a step go on to its completed(): the
  // component's compute and publish time), then `finished` (message: free text for the
  // orchestrator), and waits for the shutdown grant.
  void finish(const std::string& message = {});
  const step_latency& work() const { return work_; }
  // Heap allocations on the stepping thread from the start of a step's wake-up to its
  // completed(), summed over the steps after the first alloc_warm_up_steps (alloc_counter.hpp):
  // busride's own, and apart from them those inside the DDS vendor's calls (common::vendor_code).
  static constexpr common::step_index alloc_warm_up_steps = 1000;
  std::uint64_t step_allocations() const { return step_allocs_; }
  std::uint64_t vendor_step_allocations() const { return vendor_step_allocs_; }
  std::uint64_t steps_counted() const { return steps_counted_; }
  // Best effort: reports the failure and announces "failed".
  void fail(const std::string& message);

 private:
  void announce(const std::string& state);
  void report(common::step_index k, dds::step_status status, std::string_view message);
  void pump(std::chrono::nanoseconds timeout);
  // Whether pred() holds now, after filing what has arrived; never blocks (run_steps asks it
  // before it would wait, so that what a component holds goes out first).
  bool poll(const std::function<bool()>& pred);
  // What every wait does before it blocks: probe until the run is on, end on the shutdown grant
  // (what() names what was awaited; it is built only then).
  void check_while_waiting(const std::function<std::string()>& what);
  [[noreturn]] void throw_idle(const std::string& what) const;  // nothing arrived for idle

  // Files the samples of one grant topic; `step_grants`: this topic carries the step grants.
  void take_grants(dds::reader<dds::step_grant>& reader, const char* topic, bool& probe_seen,
                   bool step_grants);
  dds::step_grant grant_;     // every grant is taken into this one ...
  std::string grant_sender_;  // ... its writer's GUID prefix into this
  dds::step_report report_;   // and every report written from this one

  dds::participant& p_;
  std::string id_, kind_, run_, group_;
  timeouts timeouts_;
  pacing pacing_;
  dds::reader<dds::step_grant> control_;
  const char* grant_topic_;  // step_grant, or lead_grant for a source that leads
  std::optional<dds::reader<dds::step_grant>> grants_;
  dds::writer<dds::step_report> reports_;
  dds::writer<dds::announcement> announcements_;
  dds::reader<dds::scenario_assignment> assignments_;
  sender_guard guard_;  // assignment, grants and run control: one orchestrator
  std::vector<std::function<void()>> drains_;
  void probe_if_due();

  std::optional<grant_policy> policy_;
  std::function<void()> probe_;
  std::chrono::steady_clock::time_point last_probe_{};
  bool control_synced_ = false;  // a probe came through on the run-control topic
  bool grant_synced_ = false;    // ... and on the step-grant topic (sources only)
  common::step_index granted_ = -1;
  common::step_index lead_ = 0;
  common::step_index last_reported_ = -1;
  step_latency work_;
  std::chrono::steady_clock::time_point woke_{};  // when the last wait() returned
  // The step path of the stepping thread's allocation count: from the start of a wake-up to the
  // end of what follows a step's completed() (its writes after the report, flushed batches),
  // which counts with that step; not what the vendor's thread does between wake-ups.
  void step_path_begins();
  void step_path_ends();
  void count_tail();  // what followed the last completed() so far, if it is counted
  bool tail_counted_ = false;
  std::uint64_t alloc_base_ = 0, vendor_alloc_base_ = 0;
  std::uint64_t step_allocs_ = 0, vendor_step_allocs_ = 0, steps_counted_ = 0;
  bool alloc_trap_ = false;  // BUSRIDE_ALLOC_TRAP
  bool started_ = false;     // the first grant of the run arrived (on either topic)
  bool shutdown_ = false;
  bool orchestrator_seen_ = false;
  std::optional<endpoint_marks> last_run_;
  bool warm_ = false;
  bool on_receive_thread_ = steps_on_receive_thread();
};

// The message of a warm component's probe report (a cold one's is "probe").
inline constexpr const char* warm_probe_message = "probe warm";

class coordinator {
 public:
  coordinator(dds::participant& p, std::string run, std::vector<std::string> components,
              grant_policy policy, timeouts t = {});

  void assign(const dds::scenario_assignment& a);
  // The participant-name group of the members, whose lost leases fail the run: the run
  // (default), or the pool whose processes serve run after run ("<id>@<pool>").
  void set_participant_group(std::string group) { group_ = std::move(group); }
  // The participant's marks at the end of its last completed run (see endpoint_marks).
  void set_last_run(endpoint_marks marks) { last_run_ = marks; }
  // After wait_ready: whether this participant and every component started warm (each on the
  // endpoints and matches of its last run).
  bool warm_start() const;
  // How `component` takes part (as its own runtime was told): whether it reads step grants and
  // how far it may lag before it holds the grant back (a pure sink such as an evaluator: off the
  // critical path, with a bound that keeps the transport's queues finite; a component upstream
  // of the chain's end: never).
  void set_pacing(const std::string& component, const pacing& pace);
  void add_drain(std::function<void()> drain) { drains_.push_back(std::move(drain)); }
  // Called on every wake-up; may throw run_failure (e.g. a child process exited).
  void set_watchdog(std::function<void()> watchdog) { watchdog_ = std::move(watchdog); }
  // Grants on the wall clock (see realtime_pacing); throws std::invalid_argument for a factor
  // that is not positive or a step that is not.
  void set_realtime(const realtime_pacing& pacing);
  // Steps completed later than deadline + tolerance, and the worst lateness (ns; negative: every
  // step completed before its deadline). Only with set_realtime().
  std::int64_t overruns() const { return stats_ ? stats_->overruns() : 0; }
  // Steps after step 0 not timed: without live sources step 1 (the first do_step), with them
  // those granted before the run caught up with them.
  common::step_index warm_up_steps() const { return warm_up_; }
  // Lateness histogram, overrun bursts and 1 s window factors; only with set_realtime().
  const realtime_stats* realtime_figures() const { return stats_ ? &*stats_ : nullptr; }
  common::time_ns max_lateness_ns() const { return max_lateness_ns_; }
  // Waits until every component announced "ready" for this run and own_matched() holds.
  void wait_ready(const std::function<bool()>& own_matched);
  // Grants steps until every component reported `finished`. Throws run_failure naming the
  // component and its last reported step when one fails or its participant is lost.
  void run();
  // Blocks until pred() holds (failures are watched as in run()).
  void wait(const std::function<bool()>& pred, const std::string& what);
  // The same, with `what` built only when a message needs it (a step's wait allocates nothing).
  void wait(const std::function<bool()>& pred, const std::function<std::string()>& what);
  // grant_shutdown; waits for its acknowledgement (bounded) unless told not to: a pool's
  // processes outlive the run and read it from the reliable reader they keep.
  void shutdown(bool wait_for_acks = true);
  void abort();  // grant_abort, best effort

  common::step_index last_reported(const std::string& component) const;
  const std::string& finish_message(const std::string& component) const;
  // The component's own step work latency as it reported it ("p50 p99 max count" in µs), then its
  // process's peak resident memory in KiB; empty before it finished.
  const std::string& work_report(const std::string& component) const;
  // The last progress report of `component` (a live source's figures so far); empty before.
  const std::string& progress_message(const std::string& component) const;
  // "vehicle at step 12" for a component, as used in failure messages.
  std::string where(const std::string& component) const;
  const std::vector<std::string>& components() const { return components_; }
  common::step_index granted() const { return granted_; }
  // Grant-to-completion latency of every grant of the run (see step_latency.hpp); in real time
  // of the timed grants only, the warm-up's (step 0's grant, and step 1's without live sources
  // or with them those before the run caught up with them) apart in warm_up_latency().
  const step_latency& latency() const { return latency_; }
  const step_latency& warm_up_latency() const { return warm_up_latency_; }
  // When the components that bound the grant completed the last step (before the sinks' own
  // end of run: the evaluator's rating and its metrics); empty before.
  std::optional<std::chrono::steady_clock::time_point> last_step_completed() const {
    return last_step_completed_;
  }

 private:
  struct member {
    common::step_index done = -1;
    pacing pace;
    bool ready = false;
    bool synced = false;  // its probe report arrived
    bool warm = false;    // ... and said it started warm
    bool finished = false;
    std::string message;
    std::string work;
    std::string progress;
    std::int64_t pid = 0;
    // A live source's clock (realtime_pacing::clocked_by), once reported.
    bool clocked = false;
    std::optional<std::pair<common::time_ns, double>> clock;  // offset, drift (fraction)
  };
  void pump(std::chrono::nanoseconds timeout);
  void grant_if_due();
  [[noreturn]] void throw_stalled(const std::string& what) const;  // run_failure with status
  int leading_sources() const;  // members that read the lead-grant topic
  // Realtime: when step k may be granted (CLOCK_MONOTONIC ns); requires clock_known().
  common::time_ns due(common::step_index k) const;
  // The newest step due at `now_ns` (-1: none); requires clock_known().
  common::step_index due_by(common::time_ns now_ns) const;
  bool clocked() const { return realtime_ && !realtime_->clocked_by.empty(); }
  bool clock_known() const;
  // Blocks until data arrives or `timeout` passes; in real time not past the next grant's time.
  bool idle_wait(std::chrono::nanoseconds timeout);

  dds::participant& p_;
  std::string run_, group_;
  std::vector<std::string> components_;
  grant_policy policy_;
  timeouts timeouts_;
  dds::writer<dds::step_grant> grants_;       // step grants, to the sources
  dds::writer<dds::step_grant> lead_grants_;  // every lead_grant_stride-th, to leading sources
  dds::writer<dds::step_grant> control_;      // probe, shutdown, abort, to everyone
  dds::reader<dds::step_report> reports_;
  dds::reader<dds::announcement> announcements_;
  dds::writer<dds::scenario_assignment> assignments_;
  dds::writer<dds::announcement> announce_;
  std::map<std::string, member, std::less<>> members_;
  dds::step_report report_;  // every report is taken into this one, and every announcement ...
  dds::announcement announcement_;
  std::string sender_;  // ... its writer's GUID prefix into this
  sender_guard guard_;  // each member's reports and announcements: one participant
  std::vector<std::function<void()>> drains_;
  std::function<void()> watchdog_;
  common::step_index granted_ = -1;
  common::step_index lead_granted_ = -1;  // the last grant on the lead-grant topic
  // Grants written and not yet completed by the components that bound the grant: (step, when).
  std::vector<std::pair<common::step_index, std::chrono::steady_clock::time_point>> in_flight_;
  step_latency latency_, warm_up_latency_;
  std::optional<std::chrono::steady_clock::time_point> last_step_completed_;
  bool running_ = false;
  std::optional<endpoint_marks> last_run_;
  bool warm_ = false;  // this participant's part of warm_start()
  std::optional<realtime_pacing> realtime_;
  std::optional<common::time_ns> t0_;
  std::optional<realtime_stats> stats_;
  common::step_index timed_ = -1;        // the last step whose lateness was taken (or skipped)
  common::step_index first_timed_ = -1;  // clocked: the first step granted on the sources' time
  common::step_index warm_up_ = 0;
  common::time_ns max_lateness_ns_ = std::numeric_limits<common::time_ns>::min();
  // BUSRIDE_TRACE_MARKER=PATH (e.g. /sys/kernel/tracing/trace_marker): one line per overrun, to
  // find it in a kernel trace (docs/realtime-stalls.md); unbuffered, so a line is one write.
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> trace_marker_{nullptr, &std::fclose};
};

}  // namespace busride::runtime
