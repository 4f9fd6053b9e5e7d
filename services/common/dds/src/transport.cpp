// Vendor-neutral parts of the transport: vendor names, domain ids, profile choice, waiting.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>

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
}  // namespace detail

participant::participant(vendor v, int domain_id, std::string name)
    : notifier_(std::make_shared<notifier>()),
      writers_(std::make_shared<detail::writer_registry>()),
      vendor_(v),
      domain_id_(domain_id),
      name_(std::move(name)) {}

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
