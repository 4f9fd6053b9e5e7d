#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "busride/orchestration/process.hpp"

namespace busride::orchestration {

bool child_exit::clean() const {
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

std::string child_exit::describe() const {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
           ::strsignal(WTERMSIG(status)) + ")";
  return "stopped (status " + std::to_string(status) + ")";
}

child_processes::~child_processes() {
  terminate_all(std::chrono::milliseconds(200));
}

pid_t child_processes::spawn(const std::string& name, const std::vector<std::string>& argv) {
  // Everything the child needs is prepared before fork: after it only async-signal-safe calls.
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  std::fflush(nullptr);  // buffered output must not be written twice
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork for " + name + " failed: " + std::strerror(errno));
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(126);  // the parent died before prctl took effect
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also from the parent, so signal_all never races the child's setpgid
  children_.push_back({name, pid});
  return pid;
}

std::vector<child_exit> child_processes::poll() {
  std::vector<child_exit> out;
  for (auto it = children_.begin(); it != children_.end();) {
    int status = 0;
    const pid_t r = ::waitpid(it->pid, &status, WNOHANG);
    if (r == it->pid || (r < 0 && errno == ECHILD)) {
      out.push_back({it->name, it->pid, r == it->pid ? status : 0});
      it = children_.erase(it);
    } else {
      ++it;
    }
  }
  return out;
}

std::vector<child_exit> child_processes::wait_all(std::chrono::milliseconds timeout) {
  std::vector<child_exit> out;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    auto done = poll();
    out.insert(out.end(), done.begin(), done.end());
    if (children_.empty() || std::chrono::steady_clock::now() > deadline) return out;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // reaping only, not a handshake
  }
}

void child_processes::signal_all(int sig) {
  for (const auto& c : children_) ::kill(-c.pid, sig);
}

void child_processes::terminate_all(std::chrono::milliseconds grace) {
  if (children_.empty()) return;
  signal_all(SIGTERM);
  wait_all(grace);
  signal_all(SIGKILL);
  for (const auto& c : children_) {
    int status = 0;
    ::waitpid(c.pid, &status, 0);
  }
  children_.clear();
}

}  // namespace busride::orchestration
