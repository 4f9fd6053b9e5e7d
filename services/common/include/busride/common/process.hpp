#pragma once
// Child processes, started one way everywhere: posix_spawnp with an argv (never a shell, so no
// argument is ever interpreted), optionally with its output in a file, in another working
// directory, with a given environment, in its own process group. The `process` returned owns the
// child: one not waited for is killed and reaped when it is destroyed, so none outlives its owner.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace busride::common {

struct spawn_options {
  std::filesystem::path working_directory;              // empty: this process's
  std::optional<std::filesystem::path> stdout_file;     // truncated; none: inherited
  std::optional<std::filesystem::path> stderr_file;     // truncated; none: inherited
  bool stderr_to_stdout = false;                        // stderr goes where stdout goes (one log)
  std::optional<std::vector<std::string>> environment;  // "NAME=value" entries; none: inherited
  bool own_process_group = false;  // the child leads a new process group; kill() signals it all
  bool default_signals = false;    // SIGINT and SIGTERM at their defaults, no signal blocked
  // The child is SIGKILLed when this thread's process dies, even by SIGKILL. posix_spawn cannot
  // set PR_SET_PDEATHSIG, so the child sets it itself: it must call apply_parent_death_signal()
  // first thing (busride's main does).
  bool die_with_parent = false;
};

class process {
 public:
  process() = default;
  process(process&& other) noexcept;
  process& operator=(process&& other) noexcept;
  process(const process&) = delete;
  process& operator=(const process&) = delete;
  ~process();  // a child still running is SIGKILLed (its group too, if it leads one) and reaped

  pid_t pid() const { return pid_; }
  const std::string& program() const { return program_; }
  bool running() const { return pid_ > 0; }  // started and not yet reaped

  // The waitpid status once the child has exited (it is then reaped); never blocks.
  std::optional<int> try_wait();
  int wait();
  // The status, or none when `timeout` passed first (the child is left running).
  std::optional<int> wait_for(std::chrono::milliseconds timeout);
  // Sends `sig` to the child (to its process group if it leads one).
  void kill(int sig) const;
  // SIGTERM, up to `grace` to exit, then SIGKILL; returns the status.
  int terminate(std::chrono::milliseconds grace);
  // Gives up ownership: the caller waits for the pid from now on.
  pid_t release();

 private:
  friend process spawn(const std::vector<std::string>&, const spawn_options&);
  pid_t pid_ = -1;
  bool group_ = false;
  std::string program_;
};

// Starts argv[0] (looked up in PATH when it has no '/') with arguments argv[1...]. Throws
// std::runtime_error naming the program when it cannot be started (not found, not executable, an
// output file that cannot be opened, a working directory that does not exist).
process spawn(const std::vector<std::string>& argv, const spawn_options& options = {});

// This process's environment ("NAME=value" entries) with `overrides` (name, value) replacing or
// adding variables: for spawn_options::environment.
std::vector<std::string> environment_with(
    const std::vector<std::pair<std::string, std::string>>& overrides);

// An exit code from a waitpid status: the child's own, or 128 + the signal that killed it.
int exit_code(int status);
// "exited with status 1", "was killed by signal 9 (Killed)".
std::string describe_status(int status);

// In a child started with die_with_parent: asks the kernel for SIGKILL when the parent dies, and
// exits at once (126) if it already has. Does nothing in a process not started so.
void apply_parent_death_signal();

}  // namespace busride::common
