#pragma once
// The live view of a run or a sweep in the browser (`busride run|sweep --monitor`): an HTTP
// server (cpp-httplib) that serves one page, Chart.js from Debian's libjs-chart.js, the state as
// JSON (GET /api/state) and its updates as Server-Sent Events (GET /api/events). No DDS: the run
// and the sweep hand it frames.
//
// The step path never waits here. A producer offers a frame with try_publish(), which takes the
// state only when its lock is free and otherwise leaves the frame with the producer (to be
// offered again with more rows later); the HTTP threads copy the state under that lock and
// serialise and send it outside it. Each client is sent the newest frame when it is ready for
// one: the frames published while it was busy (a slow or stalled client) are dropped for it and
// counted (dropped_frames, shown on the page and in /api/state).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace busride::monitor {

struct endpoint {
  std::string address = "127.0.0.1";
  int port = 0;  // 0: any free port (the log and url() name it)
};

// "[ADDRESS:]PORT" (IPv4 address, or [IPv6]); the address defaults to 127.0.0.1. Throws
// common::input_error naming `option` for a malformed text or a port outside 0..65535.
endpoint parse_endpoint(const std::string& text, const std::string& option);

// --monitor-linger-s of `run` and `sweep`: 0 to 86400 s, and above 0 only with a --monitor
// (`monitor` is that option's text). Throws common::input_error naming --monitor-linger-s.
void check_linger(const std::string& monitor, double linger_s);

// Chart.js as Debian's libjs-chart.js installs it: BUSRIDE_CHART_JS if set, else
// /usr/share/javascript/chart.js/chart.min.js (or chart.js). Throws common::input_error naming
// `option` and the package when none is there.
std::filesystem::path find_chart_js(const std::string& option);

// The pages (monitor_pages.cpp): HTML and script, plotting with /chart.js.
const std::string& run_page();
const std::string& sweep_page();
const std::string& scenario_page();  // /scenario?id=ID: one finished scenario of a sweep

// What a producer hands over: the state shown (replaces the last one) and rows appended to the
// time series (the first value of a row is its time in s).
struct frame {
  nlohmann::json state = nlohmann::json::object();
  std::vector<std::vector<double>> rows;
  // When set, the state is what this returns, called on an HTTP thread when a client first
  // needs it: a producer on a step path only moves the numbers it captured, and the JSON is
  // built off that path.
  std::function<nlohmann::json()> make_state;
};

class server {
 public:
  // Binds the listening socket now, so that a port in use or an address that is not on this
  // machine fails before anything else starts: throws common::input_error naming `option` and
  // ADDRESS:PORT. Chart.js is found (find_chart_js) here too.
  server(const endpoint& at, std::string page, const std::string& option);
  ~server();
  server(const server&) = delete;
  server& operator=(const server&) = delete;

  // The names of the time series' columns after time_s, and how many seconds of rows are kept
  // for a client that connects (before start()).
  void set_series(std::vector<std::string> names, double window_s);
  // Files of the folders in `dir` served at PREFIX/FOLDER/FILE (a sweep's scenario folders),
  // before start().
  void mount(const std::string& prefix, const std::filesystem::path& dir);
  // Serves on threads of its own from now on.
  void start();
  // Never blocks: when the state's lock is free, takes the frame (leaving it empty) and
  // returns true; otherwise returns false and the frame stays with the caller.
  bool try_publish(frame& f);
  // Takes the lock (off the step path: the start and the end of a run, a sweep's progress).
  void publish(frame f);
  // Stops serving: closes the listening socket and every connection.
  void stop();

  std::string url() const;
  const endpoint& bound() const { return at_; }
  std::uint64_t frames_published() const { return version_.load(); }
  // Frames that some client was not sent (it was still busy with an earlier one, or gone).
  std::uint64_t dropped_frames() const;

 private:
  struct client {
    std::atomic<std::uint64_t> last_sent{0};  // version
    std::uint64_t last_row = 0;               // sequence number of the last row sent
  };
  struct snapshot {
    std::uint64_t version = 0;
    nlohmann::json state;
    std::vector<std::vector<double>> rows;
    std::uint64_t last_row = 0;
  };
  snapshot copy_since(std::uint64_t version_seen, std::uint64_t row_seen, bool wait);
  std::string state_json() const;
  std::string frame_text(const snapshot& s, bool first) const;
  void client_gone(const std::shared_ptr<client>& c);

  struct impl;
  std::unique_ptr<impl> http_;
  endpoint at_;
  std::string page_;
  std::filesystem::path chart_js_;
  std::thread thread_;

  // The state, made from state_maker_ first where one was handed over (under state_mutex_).
  void materialize() const;

  mutable std::mutex state_mutex_;  // the producer only ever try_locks it
  std::condition_variable published_;
  mutable nlohmann::json state_ = nlohmann::json::object();
  mutable std::function<nlohmann::json()> state_maker_;
  std::deque<std::pair<std::uint64_t, std::vector<double>>> rows_;  // (sequence, row)
  std::uint64_t row_sequence_ = 0;
  std::vector<std::string> series_names_;
  double window_s_ = 10;
  std::atomic<std::uint64_t> version_{0};
  std::atomic<bool> stopping_{false};

  mutable std::mutex clients_mutex_;  // never taken by the producer
  std::set<std::shared_ptr<client>> clients_;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace busride::monitor
