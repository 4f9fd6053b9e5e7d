// Vendor-neutral parts of the transport: vendor names, domain ids, profile choice, waiting.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <tuple>
#include <type_traits>
#include <vector>

#include "backend.hpp"
#include "busride/common/config_dir.hpp"
#include "busride/common/error.hpp"

namespace busride::dds {

vendor parse_vendor(const std::string& text) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
  if (t == "fast" || t == "fastdds" || t == "fast-dds" || t == "fastrtps") return vendor::fast;
  if (t == "cyclone" || t == "cyclonedds" || t == "cyclone-dds") return vendor::cyclone;
  throw common::input_error("dds vendor",
                            "unknown DDS vendor '" + text + "' (expected 'fast' or 'cyclone')");
}

const char* to_string(vendor v) {
  return v == vendor::fast ? "fast" : "cyclone";
}

bool is_safe_domain_id(int d) {
  return (d >= 0 && d <= 101) || (d >= 215 && d <= 232);
}

int validate_domain_id(int d, const std::string& where) {
  if (!is_safe_domain_id(d))
    throw common::input_error(where, "DDS domain id " + std::to_string(d) +
                                         " is outside 0-101 and 215-232 (other ids put RTPS "
                                         "ports in the Linux ephemeral range or above 65535)");
  return d;
}

int pick_domain_id(std::uint64_t seed) {
  constexpr std::uint64_t low = 102, high = 18;  // 0..101 and 215..232
  const auto i = static_cast<int>(seed % (low + high));
  return i < static_cast<int>(low) ? i : 215 + (i - static_cast<int>(low));
}

namespace detail {
// The live writers of a participant; shared with them, since a writer may outlive its
// participant object.
struct writer_registry {
  std::mutex mutex;
  std::set<writer_impl*> live;
};

writer_impl::~writer_impl() {
  if (!registry_) return;
  std::lock_guard lock(registry_->mutex);
  registry_->live.erase(this);
}

// Takes and drops every sample a reader of `type` holds.
void discard_samples(topic_type type, reader_impl& r) {
  switch (type) {
#define BUSRIDE_CASE(N, I)                 \
  case topic_type::N: {                    \
    N sample;                              \
    while (r.take_one(&sample, nullptr)) { \
    }                                      \
    return;                                \
  }
    BUSRIDE_DDS_TOPICS(BUSRIDE_CASE)
#undef BUSRIDE_CASE
  }
}

// The endpoints a participant keeps (participant::keep_endpoints): the idle ones by what they
// are, and how many endpoints it made. Shared with the handles, which may outlive the participant.
struct endpoint_shelf {
  using key = std::tuple<topic_type, std::string, qos_kind>;
  std::mutex mutex;
  bool keep = false;
  bool closed = false;  // the participant is gone: a returned endpoint is deleted
  std::uint64_t created = 0;
  std::multimap<key, std::unique_ptr<writer_impl>> writers;
  std::multimap<key, std::unique_ptr<reader_impl>> readers;

  // An endpoint of `k`: a kept one if there is one, else a new one from make(); wrapped so that
  // it comes back here when its handle goes (when keeping).
  template <class kept, class impl, class make_fn>
  static std::unique_ptr<impl> get(const std::shared_ptr<endpoint_shelf>& self,
                                   std::multimap<key, std::unique_ptr<impl>> endpoint_shelf::*idle,
                                   key k, const make_fn& make) {
    std::unique_ptr<impl> e;
    bool keep;
    {
      std::lock_guard lock(self->mutex);
      keep = self->keep;
      auto& from = (*self).*idle;
      if (const auto it = keep ? from.find(k) : from.end(); it != from.end()) {
        e = std::move(it->second);
        from.erase(it);
      }
      // A run takes its endpoints back as it starts: what the idle readers queued meanwhile (a
      // reader this run does not use, e.g. the time series of the run before) goes, so an idle
      // reader never holds more than one run's samples.
      if (keep)
        for (auto& [key, r] : self->readers) discard_samples(std::get<0>(key), *r);
    }
    if (!e) {
      e = make();
      std::lock_guard lock(self->mutex);
      ++self->created;
    }
    if (!keep) return e;
    return std::make_unique<kept>(std::move(e), self, idle, std::move(k));
  }
};

namespace {
// The handle's side of a kept endpoint: forwards to it and, when the handle goes, puts it back.
template <class impl>
class kept_base : public impl {
 public:
  using idle_map = std::multimap<endpoint_shelf::key, std::unique_ptr<impl>>;
  kept_base(std::unique_ptr<impl> e, std::shared_ptr<endpoint_shelf> shelf,
            idle_map endpoint_shelf::*idle, endpoint_shelf::key k)
      : e_(std::move(e)), shelf_(std::move(shelf)), idle_(idle), key_(std::move(k)) {}
  ~kept_base() override {
    std::unique_lock lock(shelf_->mutex);
    if (shelf_->closed) {
      lock.unlock();
      e_.reset();  // the vendor's delete, outside our lock
      return;
    }
    // What the run left in a reader is of no later run.
    if constexpr (std::is_same_v<impl, reader_impl>) discard_samples(std::get<0>(key_), *e_);
    ((*shelf_).*idle_).emplace(std::move(key_), std::move(e_));
  }

 protected:
  std::unique_ptr<impl> e_;

 private:
  std::shared_ptr<endpoint_shelf> shelf_;
  idle_map endpoint_shelf::*idle_;
  endpoint_shelf::key key_;
};
class kept_writer final : public kept_base<writer_impl> {
 public:
  using kept_base::kept_base;
  void write(const void* sample) override { e_->write(sample); }
  int matched() const override { return e_->matched(); }
  bool wait_for_acks(std::chrono::nanoseconds timeout) override {
    return e_->wait_for_acks(timeout);
  }
  bool in_sync() override { return e_->in_sync(); }
};
class kept_reader final : public kept_base<reader_impl> {
 public:
  using kept_base::kept_base;
  bool take_one(void* sample, std::string* sender) override { return e_->take_one(sample, sender); }
  int matched() const override { return e_->matched(); }
};
}  // namespace
}  // namespace detail

participant::participant(vendor v, int domain_id, std::string name)
    : notifier_(std::make_shared<notifier>()),
      writers_(std::make_shared<detail::writer_registry>()),
      shelf_(std::make_shared<detail::endpoint_shelf>()),
      vendor_(v),
      domain_id_(domain_id),
      name_(std::move(name)) {}

participant::~participant() {
  // The kept endpoints go with the participant (a handle still out deletes its own on return);
  // deleted outside the shelf's lock, as the vendor's delete may wait for its listeners.
  decltype(shelf_->writers) w;
  decltype(shelf_->readers) r;
  std::lock_guard lock(shelf_->mutex);
  shelf_->closed = true;
  w.swap(shelf_->writers);
  r.swap(shelf_->readers);
}

void participant::keep_endpoints() {
  std::lock_guard lock(shelf_->mutex);
  shelf_->keep = true;
}

std::uint64_t participant::endpoints_created() const {
  std::lock_guard lock(shelf_->mutex);
  return shelf_->created;
}

std::uint64_t participant::match_changes() const {
  std::lock_guard lock(notifier_->mutex);
  return notifier_->matches;
}

std::unique_ptr<detail::writer_impl> participant::writer_for(detail::topic_type type,
                                                             const std::string& topic_name,
                                                             qos_kind qos) {
  return detail::endpoint_shelf::get<detail::kept_writer>(
      shelf_, &detail::endpoint_shelf::writers, {type, topic_name, qos},
      [&] { return make_writer(type, topic_name, qos); });
}

std::unique_ptr<detail::reader_impl> participant::reader_for(detail::topic_type type,
                                                             const std::string& topic_name,
                                                             qos_kind qos) {
  return detail::endpoint_shelf::get<detail::kept_reader>(
      shelf_, &detail::endpoint_shelf::readers, {type, topic_name, qos},
      [&] { return make_reader(type, topic_name, qos); });
}

std::unique_ptr<detail::writer_impl> participant::listed(std::unique_ptr<detail::writer_impl> w) {
  std::lock_guard lock(writers_->mutex);
  writers_->live.insert(w.get());
  w->registry_ = writers_;
  return w;
}

bool participant::writers_in_sync() {
  std::lock_guard lock(writers_->mutex);
  bool all = true;
  for (auto* w : writers_->live) all = w->in_sync() && all;  // each gets its check
  return all;
}

void participant::set_data_hook(std::function<void()> hook) {
  std::lock_guard lock(notifier_->mutex);
  notifier_->data_hook =
      hook ? std::make_shared<const std::function<void()>>(std::move(hook)) : nullptr;
}

wait_result participant::wait_for_data(std::chrono::nanoseconds timeout) {
  std::unique_lock lock(notifier_->mutex);
  notifier_->cv.wait_for(lock, timeout, [&] { return notifier_->data || notifier_->peers; });
  wait_result r{notifier_->data, notifier_->peers};
  notifier_->data = false;
  notifier_->peers = false;
  return r;
}

bool participant::wait_until(const std::function<bool()>& pred, std::chrono::nanoseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    std::uint64_t seen;
    {
      std::lock_guard lock(notifier_->mutex);
      seen = notifier_->generation;
    }
    // pred may call into DDS (matched counts), so it runs without our lock held.
    if (pred()) return true;
    std::unique_lock lock(notifier_->mutex);
    if (!notifier_->cv.wait_until(lock, deadline, [&] { return notifier_->generation != seen; }))
      return pred();
  }
}

std::vector<peer_event> participant::take_peer_events() {
  std::lock_guard lock(notifier_->mutex);
  std::vector<peer_event> out;
  out.swap(notifier_->events);
  notifier_->peers = false;
  return out;
}

std::string participant::peer_name(const std::string& guid) const {
  std::lock_guard lock(notifier_->mutex);
  const auto it = notifier_->names.find(guid);
  return it == notifier_->names.end() ? std::string() : it->second;
}

std::unique_ptr<participant> make_participant(vendor v, int domain_id, const std::string& name,
                                              const participant_options& options) {
  validate_domain_id(domain_id);
  if (options.lease < std::chrono::milliseconds(100))
    throw common::input_error("participant_options.lease",
                              "participant lease must be at least 100 ms");
  if (!detail::wildcard_binds_go_to_loopback()) {
    static bool warned = false;  // once per process
    if (!warned)
      std::fprintf(stderr,
                   "busride dds: warning: wildcard binds are NOT confined to loopback "
                   "(BUSRIDE_DDS_ALLOW_WILDCARD_BIND=1)\n");
    warned = true;
  }
  return v == vendor::fast ? detail::make_fast_participant(domain_id, name, options)
                           : detail::make_cyclone_participant(domain_id, name, options);
}

namespace detail {

std::string resolve_profile(vendor v, const std::string& explicit_profile) {
  std::string path = explicit_profile;
  const char* env_name =
      v == vendor::fast ? "BUSRIDE_FASTDDS_PROFILE" : "BUSRIDE_CYCLONEDDS_CONFIG";
  std::string where = "participant_options.profile";
  if (path.empty()) {
    path = network_profile_path(v);
    where = "generated from network profile " + active_network().source;
  }
  if (path.empty()) {
    where = "participant_options.profile";
    if (const char* env = std::getenv(env_name); env && *env) {
      path = env;
      where = std::string("environment variable ") + env_name;
    }
  }
  if (path.empty()) {
    path = (common::config_dir() / "dds" /
            (v == vendor::fast ? "fastdds-loopback.xml" : "cyclonedds-loopback.xml"))
               .string();
    where = "shipped loopback profile";
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw common::input_error(path, std::string(to_string(v)) + " DDS profile (" + where +
                                        ") does not exist or is not a file; refusing to fall "
                                        "back to the vendor default");
  return path;
}

std::string guid_hex(const unsigned char* bytes, std::size_t n) {
  std::string s;
  guid_hex(bytes, n, s);
  return s;
}

void guid_hex(const unsigned char* bytes, std::size_t n, std::string& out) {
  static const char* digits = "0123456789abcdef";
  out.resize(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    out[2 * i] = digits[bytes[i] >> 4];
    out[2 * i + 1] = digits[bytes[i] & 15];
  }
}

}  // namespace detail
}  // namespace busride::dds
