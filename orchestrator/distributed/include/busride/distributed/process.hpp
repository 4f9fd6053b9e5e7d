#pragma once
// Child processes of the orchestrator, started by common::spawn. Each child runs in its own
// process group and dies with the orchestrator (PR_SET_PDEATHSIG(SIGKILL), set by the child: it is
// busride itself), so nothing is orphaned even if the orchestrator is SIGKILLed; the destructor
// kills and reaps whatever is still running.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "busride/common/process.hpp"

namespace busride::orchestration {

struct child_exit {
  std::string name;
  pid_t pid = 0;
  int status = 0;                // as from waitpid
  bool clean() const;            // exited with status 0
  std::string describe() const;  // "exited with status 1", "killed by signal 9 (Killed)"
};

class child_processes {
 public:
  child_processes() = default;
  child_processes(const child_processes&) = delete;
  child_processes& operator=(const child_processes&) = delete;
  ~child_processes();

  // Starts argv[0] with argv. Throws std::runtime_error naming the program if it cannot start.
  pid_t spawn(const std::string& name, const std::vector<std::string>& argv);
  // The same, its standard output and error into the file `log` (truncated).
  pid_t spawn(const std::string& name, const std::vector<std::string>& argv,
              const std::filesystem::path& log);
  // The children running (not yet reaped): name → pid.
  std::map<std::string, pid_t> pids() const;
  // Reaps children that exited since the last call (never blocks).
  std::vector<child_exit> poll();
  // Waits up to `timeout` for every child; returns those that exited meanwhile.
  std::vector<child_exit> wait_all(std::chrono::milliseconds timeout);
  // Sends `sig` to every running child's process group.
  void signal_all(int sig);
  // SIGTERM, a grace period, SIGKILL, and reaps everything.
  void terminate_all(std::chrono::milliseconds grace = std::chrono::milliseconds(500));
  std::size_t running() const { return children_.size(); }

 private:
  struct child {
    std::string name;
    common::process process;
  };
  std::vector<child> children_;
};

}  // namespace busride::orchestration
