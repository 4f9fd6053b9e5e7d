#pragma once
// The DDS transport of busride: one small vendor-neutral interface, two backends (Fast DDS 2.9
// and Cyclone DDS 0.10) chosen at run time per process. Nothing here knows any physics.
//
//   auto p = busride::dds::make_participant(vendor::cyclone, domain, "vehicle");
//   auto grants = p->create_reader<step_grant>(topic::step_grant, qos_kind::control);
//   auto motion = p->create_writer<floor_motion>(topic::floor_motion, qos_kind::data);
//   p->wait_until([&] { return grants.matched() >= 1 && motion.matched() >= 2; }, 5s);
//   while (...) {
//     if (auto w = p->wait_for_data(2s)) { grants.take(batch); ... }
//     for (auto& e : p->take_peer_events()) if (e.kind == peer_event_kind::lost) ...
//   }
//
// Rules the backends enforce (docs/dds.md):
// - Every participant applies a loopback-only profile: the shipped configs/dds/*.xml unless an
//   explicit profile is given (participant_options::profile, a network profile named for the
//   process, network.hpp, or the environment variables BUSRIDE_FASTDDS_PROFILE /
//   BUSRIDE_CYCLONEDDS_CONFIG, in that order). There is no silent vendor default: a missing or
//   broken profile throws.
// - QoS is set explicitly on both sides (vendor defaults differ), see qos_kind.
// - Participant leases are short (1 s by default) so a dead peer is reported within ~2 s.
// - Readers, writers and the participant are thread-compatible: use one participant from one
//   thread (the listeners that wake wait_for_data run on vendor threads and are internal).
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "busride/dds/security.hpp"
#include "busride/dds/topics.hpp"

namespace busride::dds {

enum class vendor { fast, cyclone };

// "fast" / "fastdds" / "fast-dds" and "cyclone" / "cyclonedds"; anything else throws
// common::input_error naming the accepted values.
vendor parse_vendor(const std::string& text);
// Whether a writer counts a reader of its own participant among its matches: Fast DDS 2.9
// matches and delivers locally; the Cyclone backend's readers ignore their own participant
// (ignorelocal, for co-located stages).
inline bool matches_own_participant(vendor v) {
  return v == vendor::fast;
}
const char* to_string(vendor v);

// QoS families, identical on both vendors:
//   data    RELIABLE, KEEP_ALL, VOLATILE (wheel inputs, floor motion, seat forces, responses)
//   control RELIABLE, KEEP_ALL, VOLATILE (step grants, step reports, metrics)
//   state   RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 per key (announcements, scenario assignments)
// Liveliness is AUTOMATIC with the participant lease on every endpoint.
enum class qos_kind { data, control, state };

// Domain ids that keep every RTPS port below the Linux ephemeral range: 0–101 and 215–232.
bool is_safe_domain_id(int domain_id);
// Returns domain_id or throws common::input_error(where, ...) explaining the allowed ranges.
int validate_domain_id(int domain_id, const std::string& where = "domain id");
// Maps any number (e.g. a hash of the run id, or the pid) onto the safe set, deterministically.
int pick_domain_id(std::uint64_t seed);

struct participant_options {
  // Vendor profile to use instead of the shipped loopback one (Fast DDS XML profiles file, whose
  // participant profile "busride_participant" is used; or a Cyclone configuration file). Empty:
  // environment override if set, else configs/dds/{fastdds,cyclonedds}-loopback.xml.
  std::string profile;
  // Participant lease: a peer silent for this long is reported lost.
  std::chrono::milliseconds lease{1000};
  // DDS Security credentials (security.hpp); nullopt: the process's choice (use_security),
  // which is "not secure" unless set.
  std::optional<security_files> security;
};

enum class peer_event_kind { discovered, lost };
struct peer_event {
  peer_event_kind kind = peer_event_kind::discovered;
  std::string name;  // the remote participant's name (from its USER_DATA), may be empty
  std::string guid;  // the remote participant's GUID prefix in hex
};

// What woke wait_for_data. Converts to true unless the wait timed out.
struct wait_result {
  bool data = false;         // at least one reader of the participant received samples
  bool peer_events = false;  // take_peer_events() has something new
  explicit operator bool() const { return data || peer_events; }
};

class participant;

namespace detail {
enum class topic_type {
  wheel_input,
  floor_motion,
  seat_force,
  body_response,
  metric,
  step_grant,
  step_report,
  announcement,
  scenario_assignment
};
template <class T>
struct topic_type_of;
#define BUSRIDE_DDS_TOPIC_TYPE(T)                      \
  template <>                                          \
  struct topic_type_of<T> {                            \
    static constexpr topic_type value = topic_type::T; \
  };
BUSRIDE_DDS_TOPIC_TYPE(wheel_input)
BUSRIDE_DDS_TOPIC_TYPE(floor_motion)
BUSRIDE_DDS_TOPIC_TYPE(seat_force)
BUSRIDE_DDS_TOPIC_TYPE(body_response)
BUSRIDE_DDS_TOPIC_TYPE(metric)
BUSRIDE_DDS_TOPIC_TYPE(step_grant)
BUSRIDE_DDS_TOPIC_TYPE(step_report)
BUSRIDE_DDS_TOPIC_TYPE(announcement)
BUSRIDE_DDS_TOPIC_TYPE(scenario_assignment)
#undef BUSRIDE_DDS_TOPIC_TYPE

struct writer_registry;
struct endpoint_shelf;

// Type-erased endpoints: `sample` points at the vendor-neutral struct of the endpoint's type.
class writer_impl {
 public:
  virtual ~writer_impl();
  virtual void write(const void* sample) = 0;
  virtual int matched() const = 0;
  virtual bool wait_for_acks(std::chrono::nanoseconds timeout) = 0;
  // Whether a sample this writer writes now, if lost, is repaired (see
  // participant::writers_in_sync); may change from false to true, never back.
  virtual bool in_sync() = 0;

 private:
  friend class dds::participant;
  std::shared_ptr<writer_registry> registry_;  // its participant's, which lists it while it lives
};
class reader_impl {
 public:
  virtual ~reader_impl() = default;
  // `sender`, when not null, receives the GUID prefix (hex) of the participant that wrote it.
  virtual bool take_one(void* sample, std::string* sender) = 0;
  virtual int matched() const = 0;
};
}  // namespace detail

// Publishes samples of T on one topic. May outlive its participant object only as a handle that
// still works (the backends keep the vendor participant alive while endpoints exist).
template <class T>
class writer {
 public:
  explicit writer(std::unique_ptr<detail::writer_impl> impl) : impl_(std::move(impl)) {}
  // Throws std::runtime_error if the vendor rejects the sample.
  void write(const T& sample) { impl_->write(&sample); }
  // Number of matched remote (or local) readers.
  int matched() const { return impl_->matched(); }
  // Blocks until every matched reliable reader acknowledged all samples, or the timeout.
  bool wait_for_acks(std::chrono::nanoseconds timeout) { return impl_->wait_for_acks(timeout); }

 private:
  std::unique_ptr<detail::writer_impl> impl_;
};

// Takes samples of T from one topic; never blocks (wait with participant::wait_for_data).
template <class T>
class reader {
 public:
  explicit reader(std::unique_ptr<detail::reader_impl> impl) : impl_(std::move(impl)) {}
  // Takes the oldest valid sample into `out`; false when nothing is there. `sender`, when given,
  // receives the GUID prefix (hex, as in peer_event::guid) of the participant that wrote it:
  // what tells the samples of a run's own components from an intruder's with the same run id.
  // Both are assigned in place: taking into the same sample and string again and again
  // allocates nothing once they have held a sample of that size (issue 25).
  bool take_one(T& out, std::string* sender = nullptr) { return impl_->take_one(&out, sender); }
  // Appends every available sample to `out` (and, when given, its writer's participant GUID
  // prefix to `senders`, index for index); returns how many were appended.
  std::size_t take(std::vector<T>& out, std::vector<std::string>* senders = nullptr) {
    std::size_t n = 0;
    T sample;
    std::string sender;
    while (impl_->take_one(&sample, senders ? &sender : nullptr)) {
      out.push_back(std::move(sample));
      if (senders) senders->push_back(std::move(sender));
      sample = T{};
      ++n;
    }
    return n;
  }
  int matched() const { return impl_->matched(); }

 private:
  std::unique_ptr<detail::reader_impl> impl_;
};

class participant {
 public:
  virtual ~participant();
  participant(const participant&) = delete;
  participant& operator=(const participant&) = delete;

  template <class T>
  writer<T> create_writer(const std::string& topic_name, qos_kind qos) {
    return writer<T>(listed(writer_for(detail::topic_type_of<T>::value, topic_name, qos)));
  }
  template <class T>
  reader<T> create_reader(const std::string& topic_name, qos_kind qos) {
    return reader<T>(reader_for(detail::topic_type_of<T>::value, topic_name, qos));
  }

  // Blocks (no polling) until a reader of this participant received data, a peer event was
  // queued, or the timeout passed. Each arrival is reported once: after a wake with data the
  // caller should drain its readers with take(); samples that arrive meanwhile wake the next call.
  wait_result wait_for_data(std::chrono::nanoseconds timeout);
  // Blocks until pred() is true or the timeout passed; pred is re-evaluated after every event
  // (match, data, peer). Use it to start only once every expected endpoint is matched.
  bool wait_until(const std::function<bool()>& pred, std::chrono::nanoseconds timeout);
  // Remote participants discovered or lost (lease expired) since the last call.
  std::vector<peer_event> take_peer_events();
  // The name of the participant with GUID prefix `guid` (this one or a discovered remote one,
  // also after its loss); "" when it was never discovered. For messages about senders.
  std::string peer_name(const std::string& guid) const;
  // Calls `hook` on the vendor thread that delivered data to any reader of this participant,
  // after waking wait_for_data (issue 9: a step taken there saves the wake-up of a thread of
  // ours). The hook may take and write, but must not block, and may run on several vendor
  // threads at once: it serializes itself. An empty hook detaches; a call already under way
  // may still be running when this returns (runtime::listener_stepper waits it out).
  void set_data_hook(std::function<void()> hook);
  // True when every live writer of this participant is in sync: a sample it writes now, if lost,
  // will be repaired. A Cyclone 0.10 reader takes a Fast DDS writer's samples as they come until
  // it sees that writer's first heartbeat, and then gives up every sample up to the heartbeat's
  // last one that has not arrived (q_receive.c, handle_Heartbeat: gap_end_seq = lastseq + 1): a
  // step lost on the way before that is never resent and the run stalls (lossy mixed runs, seen
  // as a grant that never came). A reader acknowledges only after a heartbeat, so a Fast DDS
  // writer is in sync once a check finds all it wrote acknowledged by every matched reader (a
  // writer that wrote nothing yet counts as in sync: nothing to prove it with). A Cyclone writer
  // always is (its readers wait for its first heartbeat). Call it between probes: before a run
  // starts, components write probes until this holds.
  bool writers_in_sync();

  // Warm pools (issue 32). From this call on, a reader or writer of this participant whose
  // handle is destroyed stays on the participant, still matched, and the next create_reader or
  // create_writer of the same type, topic and QoS takes it back instead of making a new
  // endpoint: a process that serves run after run then makes its endpoints once, and no run
  // after the first waits for endpoint discovery (SEDP). A kept reader drops what it holds when
  // its handle goes, and every idle one when an endpoint is taken back (a run starting): samples
  // of a run never reach a later one's handle through it, and an idle reader holds at most one
  // run's samples. What arrives late is still the caller's to drop by its run id.
  void keep_endpoints();
  // Readers and writers made on this participant so far (an endpoint taken back from the kept
  // ones is not made again), and the match changes (a remote or local endpoint matched or
  // unmatched) its endpoints have seen: both unchanged over a run means the run started on the
  // endpoints and matches of the one before.
  std::uint64_t endpoints_created() const;
  std::uint64_t match_changes() const;

  vendor which() const { return vendor_; }
  int domain_id() const { return domain_id_; }
  const std::string& name() const { return name_; }

  // Internal: the wake-up state shared with the vendor listeners.
  struct notifier;

 protected:
  participant(vendor v, int domain_id, std::string name);
  virtual std::unique_ptr<detail::writer_impl> make_writer(detail::topic_type type,
                                                           const std::string& topic_name,
                                                           qos_kind qos) = 0;
  virtual std::unique_ptr<detail::reader_impl> make_reader(detail::topic_type type,
                                                           const std::string& topic_name,
                                                           qos_kind qos) = 0;
  std::shared_ptr<notifier> notifier_;

 private:
  std::unique_ptr<detail::writer_impl> listed(std::unique_ptr<detail::writer_impl> w);
  std::unique_ptr<detail::writer_impl> writer_for(detail::topic_type type,
                                                  const std::string& topic_name, qos_kind qos);
  std::unique_ptr<detail::reader_impl> reader_for(detail::topic_type type,
                                                  const std::string& topic_name, qos_kind qos);

  std::shared_ptr<detail::writer_registry> writers_;
  std::shared_ptr<detail::endpoint_shelf> shelf_;  // the kept endpoints (keep_endpoints)
  vendor vendor_;
  int domain_id_;
  std::string name_;
};

// KNOWN INTEROP LIMIT (measured, Fast DDS 2.9 writer -> Cyclone 0.10 volatile reader): matching
// is seen separately on each side, and even after BOTH sides report the match the Cyclone reader
// can drop the Fast writer's first samples for up to ~3 s. The cause (q_receive.c,
// handle_Heartbeat): on the first heartbeat it sees from a non-Cyclone writer, a Cyclone reader
// gives up every sample up to that heartbeat's last one that it does not hold, so whatever did
// not arrive before that heartbeat (not matched yet, or lost on a lossy link) is never resent.
// Volatile data must therefore not be relied on until an echo has proven the path, and step data
// not be written until the writer is acknowledged (participant::writers_in_sync): the
// orchestrator repeats a probe grant until each component reports it, and components probe until
// their writers are in sync. (Same-vendor pairs and Cyclone -> Fast were not seen to lose samples.)
//
// KNOWN VENDOR LIMIT (measured, Fast DDS 2.9 volatile KEEP_ALL writer, issue 9): a reader that
// matches while a sample is not yet acknowledged by the earlier readers can leave that sample in
// the writer's history for the whole run, and every Fast DDS reader then pays per heartbeat for
// the growing GAP behind it (the run slows down the longer it runs). Write to a topic with
// several readers only once all of them are matched; the Fast DDS writer also clears such a
// sample itself once everything is acknowledged (fastdds_backend.cpp).

// Creates a participant of the chosen vendor on `domain_id` (validated) with the loopback profile
// (see participant_options). Throws common::input_error for a bad domain id or profile path and
// std::runtime_error if the vendor refuses.
std::unique_ptr<participant> make_participant(vendor v, int domain_id, const std::string& name,
                                              const participant_options& options = {});

// Topic names used by the product (one place, so every component agrees).
namespace topic {
inline constexpr const char* wheel_input = "busride_wheel_input";
inline constexpr const char* floor_motion = "busride_floor_motion";
inline constexpr const char* seat_force = "busride_seat_force";
inline constexpr const char* body_response = "busride_body_response";
// BodyResponse of a body sensor beside the occupant model (--side-by-side), for the evaluator.
inline constexpr const char* measured_body = "busride_measured_body";
inline constexpr const char* metric = "busride_metric";
inline constexpr const char* step_grant = "busride_step_grant";  // sources only
// StepGrant for sources that lead the grant (a simulated road): only every few grants.
inline constexpr const char* lead_grant = "busride_lead_grant";
inline constexpr const char* run_control = "busride_run_control";  // StepGrant: probe/end/abort
inline constexpr const char* step_report = "busride_step_report";
inline constexpr const char* announcement = "busride_announcement";
inline constexpr const char* scenario_assignment = "busride_scenario_assignment";
}  // namespace topic

}  // namespace busride::dds
