#pragma once
// Headless Chromium for the tests that look at a page as a person would (the report, the live
// monitor): where it is installed, and a browser driven over the DevTools protocol on a pipe
// (--remote-debugging-pipe: requests on fd 3, answers on fd 4, each JSON message ended by a NUL),
// so a test can read a live page's DOM at any moment while it keeps following its server. The
// browser is started by this process and stopped by its pid, also when a test fails.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace busride::test {

inline std::filesystem::path find_chromium() {
  for (const char* c : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"})
    if (std::filesystem::exists(c)) return c;
  return {};
}

// The switches every test browser runs with: no sandbox (root), no GPU, nothing fetched from
// anywhere but the page's own server.
inline std::vector<std::string> chromium_switches(const std::filesystem::path& profile) {
  return {"--headless",
          "--no-sandbox",
          "--disable-gpu",
          "--disable-background-networking",
          "--disable-component-update",
          "--disable-sync",
          "--no-first-run",
          "--disable-dev-shm-usage",
          "--user-data-dir=" + profile.string()};
}

class devtools_browser {
 public:
  // Starts `chromium` with its profile in `profile` (a folder the caller owns); its output goes
  // to `log`.
  devtools_browser(const std::filesystem::path& chromium, const std::filesystem::path& profile,
                   const std::filesystem::path& log) {
    int to[2], from[2];
    if (::pipe(to) != 0 || ::pipe(from) != 0) throw std::runtime_error("pipe failed");
    auto argv = chromium_switches(profile);
    argv.insert(argv.begin(), chromium.string());
    argv.push_back("--remote-debugging-pipe");
    argv.push_back("about:blank");
    std::vector<char*> c;
    for (auto& a : argv) c.push_back(a.data());
    c.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
      const int in = ::dup(to[0]), out = ::dup(from[1]);  // above 4 before moving them there
      ::dup2(in, 3);
      ::dup2(out, 4);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      for (int f = 5; f < 1024; ++f) ::close(f);
      ::execv(c[0], c.data());
      ::_exit(127);
    }
    ::close(to[0]);
    ::close(from[1]);
    to_ = to[1];
    from_ = from[0];
    if (pid_ < 0) throw std::runtime_error("fork failed");
  }
  ~devtools_browser() {
    if (to_ >= 0) {
      try {
        send({{"id", ++id_}, {"method", "Browser.close"}, {"params", nlohmann::json::object()}});
      } catch (const std::exception&) {
      }
      ::close(to_);
    }
    if (from_ >= 0) ::close(from_);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    int status = 0;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  devtools_browser(const devtools_browser&) = delete;
  devtools_browser& operator=(const devtools_browser&) = delete;

  // A DevTools command; its "result", or std::runtime_error with the protocol's error.
  nlohmann::json call(const std::string& method,
                      const nlohmann::json& params = nlohmann::json::object(),
                      const std::string& session = "",
                      std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    nlohmann::json msg{{"id", ++id_}, {"method", method}, {"params", params}};
    if (!session.empty()) msg["sessionId"] = session;
    send(msg);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto j = receive(deadline, method);
      if (j.contains("id") && j["id"] == id_) {
        if (j.contains("error")) throw std::runtime_error(method + ": " + j["error"].dump());
        return j.value("result", nlohmann::json::object());
      }
    }
  }
  // Opens `url` in a new tab; returns the session that talks to it.
  std::string open(const std::string& url) {
    const auto target = call("Target.createTarget", {{"url", url}});
    const auto attached =
        call("Target.attachToTarget", {{"targetId", target.at("targetId")}, {"flatten", true}});
    return attached.at("sessionId").get<std::string>();
  }
  // The value of a script expression in the page (returned by value: JSON-able values).
  nlohmann::json evaluate(const std::string& session, const std::string& expression) {
    const auto r =
        call("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}}, session);
    if (r.contains("exceptionDetails"))
      throw std::runtime_error("in the page: " + r["exceptionDetails"].dump());
    return r.at("result").value("value", nlohmann::json());
  }
  pid_t pid() const { return pid_; }

 private:
  void send(const nlohmann::json& msg) {
    std::string text = msg.dump();
    text.push_back('\0');
    for (std::size_t done = 0; done < text.size();) {
      const ssize_t n = ::write(to_, text.data() + done, text.size() - done);
      if (n <= 0) throw std::runtime_error("the browser's pipe is closed");
      done += static_cast<std::size_t>(n);
    }
  }
  nlohmann::json receive(std::chrono::steady_clock::time_point deadline, const std::string& what) {
    for (;;) {
      if (const auto end = buffer_.find('\0'); end != std::string::npos) {
        const std::string msg = buffer_.substr(0, end);
        buffer_.erase(0, end + 1);
        return nlohmann::json::parse(msg);
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) throw std::runtime_error(what + ": no answer from the browser");
      pollfd p{from_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[65536];
      const ssize_t n = ::read(from_, chunk, sizeof chunk);
      if (n <= 0) throw std::runtime_error(what + ": the browser closed its pipe");
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  int id_ = 0;
  std::string buffer_;
};

}  // namespace busride::test
