#include <signal.h>
#include <sys/wait.h>

#include <thread>

#include "busride/distributed/process.hpp"

namespace busride::orchestration {

bool child_exit::clean() const {
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

std::string child_exit::describe() const {
  return common::describe_status(status);
}

child_processes::~child_processes() {
  terminate_all(std::chrono::milliseconds(200));
}

pid_t child_processes::spawn(const std::string& name, const std::vector<std::string>& argv) {
  common::spawn_options o;
  o.own_process_group = true;  // signal_all reaches whatever a component starts itself
  o.die_with_parent = true;
  auto p = common::spawn(argv, o);
  const pid_t pid = p.pid();
  children_.push_back({name, std::move(p)});
  return pid;
}

pid_t child_processes::spawn(const std::string& name, const std::vector<std::string>& argv,
                             const std::filesystem::path& log) {
  common::spawn_options o;
  o.own_process_group = true;
  o.die_with_parent = true;
  o.stdout_file = log;
  o.stderr_to_stdout = true;
  auto p = common::spawn(argv, o);
  const pid_t pid = p.pid();
  children_.push_back({name, std::move(p)});
  return pid;
}

std::map<std::string, pid_t> child_processes::pids() const {
  std::map<std::string, pid_t> out;
  for (const auto& c : children_) out[c.name] = c.process.pid();
  return out;
}

std::vector<child_exit> child_processes::poll() {
  std::vector<child_exit> out;
  for (auto it = children_.begin(); it != children_.end();) {
    const pid_t pid = it->process.pid();
    if (const auto status = it->process.try_wait()) {
      out.push_back({it->name, pid, *status});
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
  for (const auto& c : children_) c.process.kill(sig);
}

void child_processes::terminate_all(std::chrono::milliseconds grace) {
  if (children_.empty()) return;
  signal_all(SIGTERM);
  wait_all(grace);
  signal_all(SIGKILL);
  children_.clear();  // each process reaps its child as it is destroyed
}

}  // namespace busride::orchestration
