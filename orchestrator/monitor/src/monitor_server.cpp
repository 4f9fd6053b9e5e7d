// The monitor's HTTP server: cpp-httplib (Debian's libcpp-httplib) on threads of its own, fed
// by try_publish() from a run or a sweep (monitor.hpp).
#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "busride/common/error.hpp"
#include "busride/monitor/monitor.hpp"

namespace busride::monitor {
namespace {

bool is_ipv6(const std::string& address) {
  in6_addr a6{};
  return ::inet_pton(AF_INET6, address.c_str(), &a6) == 1;
}

std::string host_text(const endpoint& e) {
  return is_ipv6(e.address) ? "[" + e.address + "]" : e.address;
}

// Why binding `at` fails, found with a socket of our own set up as the server's (httplib only
// says that it failed).
std::string bind_error(const endpoint& at) {
  const bool v6 = is_ipv6(at.address);
  const int fd = ::socket(v6 ? AF_INET6 : AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return std::strerror(errno);
  int yes = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  int rc = 0;
  if (v6) {
    sockaddr_in6 sa{};
    sa.sin6_family = AF_INET6;
    sa.sin6_port = htons(static_cast<std::uint16_t>(at.port));
    ::inet_pton(AF_INET6, at.address.c_str(), &sa.sin6_addr);
    rc = ::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa);
  } else {
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(static_cast<std::uint16_t>(at.port));
    ::inet_pton(AF_INET, at.address.c_str(), &sa.sin_addr);
    rc = ::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa);
  }
  const int err = rc == 0 ? 0 : errno;
  if (rc == 0 && ::listen(fd, 1) != 0) rc = errno;
  ::close(fd);
  if (err == EADDRINUSE) return "the port is in use";
  if (err == EADDRNOTAVAIL) return "the address is not an address of this machine";
  if (err == EACCES) return "permission denied (a port below 1024 needs root)";
  return err ? std::strerror(err) : "the server could not listen there";
}

std::string read_whole(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in && !in.eof()) throw std::runtime_error("cannot read " + p.string());
  return s.str();
}

}  // namespace

void check_linger(const std::string& monitor, double linger_s) {
  if (!(linger_s >= 0) || !std::isfinite(linger_s) || linger_s > 86400)
    throw common::input_error("--monitor-linger-s", "must be 0 to 86400 seconds");
  if (monitor.empty() && linger_s > 0)
    throw common::input_error("--monitor-linger-s", "needs --monitor");
}

endpoint parse_endpoint(const std::string& text, const std::string& option) {
  const std::string where = option + " " + text;
  endpoint e;
  std::string port_text = text;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find("]:");
    if (close == std::string::npos)
      throw common::input_error(where, "expected [IPV6]:PORT, e.g. [::1]:8080");
    e.address = text.substr(1, close - 1);
    port_text = text.substr(close + 2);
    if (!is_ipv6(e.address))
      throw common::input_error(where, "'" + e.address + "' is not an IPv6 address");
  } else if (const auto colon = text.rfind(':'); colon != std::string::npos) {
    e.address = text.substr(0, colon);
    port_text = text.substr(colon + 1);
    in_addr a{};
    if (::inet_pton(AF_INET, e.address.c_str(), &a) != 1)
      throw common::input_error(where, "'" + e.address +
                                           "' is not an IPv4 address (ADDRESS:PORT, e.g. "
                                           "127.0.0.1:8080; IPv6 as [::1]:8080)");
  }
  std::size_t used = 0;
  long port = -1;
  try {
    port = std::stol(port_text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (port_text.empty() || used != port_text.size() || port < 0 || port > 65535)
    throw common::input_error(where,
                              "expected [ADDRESS:]PORT with PORT 0 to 65535 (0: any free port), "
                              "got '" +
                                  port_text + "'");
  e.port = static_cast<int>(port);
  return e;
}

std::filesystem::path find_chart_js(const std::string& option) {
  std::vector<std::filesystem::path> candidates;
  if (const char* env = std::getenv("BUSRIDE_CHART_JS"); env && *env) {
    if (!std::filesystem::is_regular_file(env))
      throw common::input_error(
          option, std::string("BUSRIDE_CHART_JS names ") + env + ", which is not a file");
    return env;
  }
  for (const char* c :
       {"/usr/share/javascript/chart.js/chart.min.js", "/usr/share/javascript/chart.js/chart.js"})
    if (std::filesystem::is_regular_file(c)) return c;
  throw common::input_error(option,
                            "the page plots with Chart.js, which is not installed: no "
                            "/usr/share/javascript/chart.js/chart.min.js (Debian package "
                            "libjs-chart.js: apt-get install libjs-chart.js, or run "
                            "scripts/setup.sh)");
}

struct server::impl {
  httplib::Server http;
  std::string chart_js;
};

server::server(const endpoint& at, std::string page, const std::string& option)
    : http_(std::make_unique<impl>()), at_(at), page_(std::move(page)) {
  chart_js_ = find_chart_js(option);
  http_->chart_js = read_whole(chart_js_);
  // SO_REUSEADDR only: httplib's default adds SO_REUSEPORT, with which a second monitor on the
  // same port would bind too and share the connections instead of being refused. A fixed send
  // buffer (inherited by every accepted connection) bounds what a client that stops reading
  // holds in the kernel: its writes block soon, and the frames it misses are counted, where an
  // autotuned buffer would swallow megabytes first.
  http_->http.set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    int send_buffer = 64 * 1024;
    ::setsockopt(sock, SOL_SOCKET, SO_SNDBUF, &send_buffer, sizeof send_buffer);
  });
  // A client that stops reading holds one HTTP thread for at most this long, never the run.
  http_->http.set_write_timeout(2, 0);
  http_->http.set_keep_alive_timeout(2);
  const std::string where = option + " " + host_text(at) + ":" + std::to_string(at.port);
  if (at.port == 0) {
    const int port = http_->http.bind_to_any_port(at.address);
    if (port <= 0) throw common::input_error(where, "cannot listen: " + bind_error(at));
    at_.port = port;
  } else if (!http_->http.bind_to_port(at.address, at.port)) {
    throw common::input_error(where, "cannot listen: " + bind_error(at));
  }

  auto& h = http_->http;
  h.Get("/", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(page_, "text/html; charset=utf-8");
  });
  h.Get("/chart.js", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(http_->chart_js, "application/javascript; charset=utf-8");
  });
  h.Get("/scenario", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(scenario_page(), "text/html; charset=utf-8");
  });
  h.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(state_json(), "application/json; charset=utf-8");
  });
  h.Get("/api/events", [this](const httplib::Request&, httplib::Response& res) {
    auto c = std::make_shared<client>();
    c->last_sent = version_.load();
    {
      std::lock_guard lk(clients_mutex_);
      clients_.insert(c);
    }
    auto first = std::make_shared<bool>(true);
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, c, first](std::size_t, httplib::DataSink& sink) {
          if (stopping_) return false;
          const std::uint64_t seen = c->last_sent.load();
          const auto snap = copy_since(seen, c->last_row, !*first);
          if (stopping_) return false;
          if (!*first && snap.version == seen) {
            static const std::string idle = ": idle\n\n";  // keeps the connection's liveness
            return sink.write(idle.data(), idle.size());
          }
          const std::string text = frame_text(snap, *first);
          if (!*first && snap.version > seen + 1) dropped_ += snap.version - seen - 1;
          if (!sink.write(text.data(), text.size())) return false;
          c->last_sent = snap.version;
          c->last_row = snap.last_row;
          *first = false;
          return true;
        },
        [this, c](bool) { client_gone(c); });
  });
}

server::~server() {
  stop();
}

void server::set_series(std::vector<std::string> names, double window_s) {
  std::lock_guard lk(state_mutex_);
  series_names_ = std::move(names);
  window_s_ = window_s;
}

void server::mount(const std::string& prefix, const std::filesystem::path& dir) {
  // The files of one folder level below `dir` (e.g. scenarios/ID/metrics.csv), read as they
  // are now. Not httplib's mount point: that would compress a CSV of megabytes with brotli at
  // its highest quality on every request (seconds of CPU the run or sweep needs).
  const std::string route = prefix + R"(/([A-Za-z0-9_.+-]+)/([A-Za-z0-9_.+-]+))";
  http_->http.Get(route, [dir](const httplib::Request& req, httplib::Response& res) {
    const std::string folder = req.matches[1], name = req.matches[2];
    const auto path = dir / folder / name;
    std::error_code ec;
    if (folder.starts_with(".") || name.starts_with(".") ||
        !std::filesystem::is_regular_file(path, ec)) {
      res.status = 404;
      res.set_content("no such file", "text/plain");
      return;
    }
    // Not a text/ type: httplib compresses those (and application/json, application/javascript
    // without parameters), and these are sent as they are.
    res.set_content(read_whole(path), "application/octet-stream");
  });
}

void server::start() {
  thread_ = std::thread([this] { http_->http.listen_after_bind(); });
  // Until the server runs, httplib's stop() would do nothing and the thread would then serve
  // for ever: a run that fails at once must still end.
  for (int i = 0; i < 5000 && !http_->http.is_running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

bool server::try_publish(frame& f) {
  std::unique_lock lk(state_mutex_, std::try_to_lock);
  if (!lk.owns_lock()) return false;
  std::swap(state_, f.state);  // the old state is freed outside the lock, below
  std::swap(state_maker_, f.make_state);
  for (auto& r : f.rows) {
    if (r.empty()) continue;
    rows_.emplace_back(++row_sequence_, std::move(r));
  }
  while (rows_.size() > 1 && rows_.back().second.front() - rows_.front().second.front() > window_s_)
    rows_.pop_front();
  ++version_;
  lk.unlock();
  published_.notify_all();
  f.rows.clear();
  f.state = nlohmann::json::object();
  f.make_state = nullptr;
  return true;
}

void server::publish(frame f) {
  std::unique_lock lk(state_mutex_);
  std::swap(state_, f.state);
  std::swap(state_maker_, f.make_state);
  for (auto& r : f.rows)
    if (!r.empty()) rows_.emplace_back(++row_sequence_, std::move(r));
  while (rows_.size() > 1 && rows_.back().second.front() - rows_.front().second.front() > window_s_)
    rows_.pop_front();
  ++version_;
  lk.unlock();
  published_.notify_all();
}

void server::stop() {
  if (stopping_.exchange(true)) return;
  published_.notify_all();
  http_->http.stop();
  if (thread_.joinable()) thread_.join();
}

std::string server::url() const {
  return "http://" + host_text(at_) + ":" + std::to_string(at_.port) + "/";
}

std::uint64_t server::dropped_frames() const {
  const std::uint64_t now = version_.load();
  std::uint64_t lag = 0;
  std::lock_guard lk(clients_mutex_);
  for (const auto& c : clients_) {
    const std::uint64_t sent = c->last_sent.load();
    if (now > sent + 1) lag += now - sent - 1;
  }
  return dropped_ + lag;
}

void server::client_gone(const std::shared_ptr<client>& c) {
  std::lock_guard lk(clients_mutex_);
  const std::uint64_t now = version_.load(), sent = c->last_sent.load();
  if (now > sent) dropped_ += now - sent;
  clients_.erase(c);
}

void server::materialize() const {
  if (!state_maker_) return;
  auto make = std::move(state_maker_);
  state_maker_ = nullptr;
  try {
    state_ = make();
  } catch (const std::exception& e) {
    state_ = {{"status", "unknown"}, {"monitor_error", e.what()}};
  }
}

server::snapshot server::copy_since(std::uint64_t version_seen, std::uint64_t row_seen, bool wait) {
  std::unique_lock lk(state_mutex_);
  if (wait)
    published_.wait_for(lk, std::chrono::milliseconds(500),
                        [&] { return version_.load() > version_seen || stopping_.load(); });
  snapshot s;
  s.version = version_.load();
  materialize();
  s.state = state_;
  for (const auto& [seq, row] : rows_)
    if (seq > row_seen) s.rows.push_back(row);
  s.last_row = row_sequence_;
  return s;
}

std::string server::state_json() const {
  nlohmann::json j;
  {
    std::lock_guard lk(state_mutex_);
    materialize();
    j = state_;
  }
  j["frames"] = version_.load();
  j["dropped_frames"] = dropped_frames();
  {
    std::lock_guard lk(clients_mutex_);
    j["clients"] = clients_.size();
  }
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string server::frame_text(const snapshot& s, bool first) const {
  nlohmann::json j;
  j["version"] = s.version;
  j["state"] = s.state;
  j["dropped_frames"] = dropped_frames();
  j["rows"] = s.rows;
  if (first) {
    std::lock_guard lk(state_mutex_);
    j["series"] = series_names_;
    j["window_s"] = window_s_;
  }
  return "data: " + j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n\n";
}

}  // namespace busride::monitor
