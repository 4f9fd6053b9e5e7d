#include "busride/common/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string_view>
#include <thread>
#include <utility>

extern char** environ;

namespace busride::common {
namespace {

// The variable that carries the parent's pid to a child started with die_with_parent.
constexpr const char* parent_pid_variable = "BUSRIDE_DIE_WITH_PARENT";

// posix_spawn's attribute and file-action objects, destroyed whatever happens.
struct spawn_setup {
  posix_spawnattr_t attr;
  posix_spawn_file_actions_t actions;
  spawn_setup() {
    ::posix_spawnattr_init(&attr);
    ::posix_spawn_file_actions_init(&actions);
  }
  ~spawn_setup() {
    ::posix_spawn_file_actions_destroy(&actions);
    ::posix_spawnattr_destroy(&attr);
  }
  spawn_setup(const spawn_setup&) = delete;
  spawn_setup& operator=(const spawn_setup&) = delete;
};

std::runtime_error spawn_error(const std::string& program, const std::string& what, int err) {
  return std::runtime_error("cannot start " + program + what + ": " + std::strerror(err));
}

}  // namespace

process::process(process&& other) noexcept
    : pid_(std::exchange(other.pid_, -1)),
      group_(other.group_),
      program_(std::move(other.program_)) {}

process& process::operator=(process&& other) noexcept {
  if (this != &other) {
    if (running()) {
      kill(SIGKILL);
      wait();
    }
    pid_ = std::exchange(other.pid_, -1);
    group_ = other.group_;
    program_ = std::move(other.program_);
  }
  return *this;
}

process::~process() {
  if (!running()) return;
  kill(SIGKILL);
  wait();
}

std::optional<int> process::try_wait() {
  if (!running()) throw std::logic_error("try_wait on a process not running: " + program_);
  int status = 0;
  pid_t r;
  while ((r = ::waitpid(pid_, &status, WNOHANG)) < 0 && errno == EINTR) {
  }
  if (r == 0) return std::nullopt;
  pid_ = -1;
  if (r < 0) return 0;  // ECHILD: reaped elsewhere (SIGCHLD ignored); nothing more to know
  return status;
}

int process::wait() {
  if (!running()) throw std::logic_error("wait on a process not running: " + program_);
  int status = 0;
  pid_t r;
  while ((r = ::waitpid(pid_, &status, 0)) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  return r < 0 ? 0 : status;
}

std::optional<int> process::wait_for(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (auto status = try_wait()) return status;
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // reaping only, not a handshake
  }
}

void process::kill(int sig) const {
  if (running()) ::kill(group_ ? -pid_ : pid_, sig);
}

int process::terminate(std::chrono::milliseconds grace) {
  kill(SIGTERM);
  if (auto status = wait_for(grace)) return *status;
  kill(SIGKILL);
  return wait();
}

pid_t process::release() {
  return std::exchange(pid_, -1);
}

process spawn(const std::vector<std::string>& argv, const spawn_options& o) {
  if (argv.empty() || argv[0].empty()) throw std::invalid_argument("spawn: no program given");
  const std::string& program = argv[0];
  spawn_setup s;
  short flags = 0;
  if (o.own_process_group) {
    flags |= POSIX_SPAWN_SETPGROUP;
    ::posix_spawnattr_setpgroup(&s.attr, 0);
  }
  if (o.default_signals) {
    sigset_t defaults, none;
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGINT);
    sigaddset(&defaults, SIGTERM);
    sigemptyset(&none);
    ::posix_spawnattr_setsigdefault(&s.attr, &defaults);
    ::posix_spawnattr_setsigmask(&s.attr, &none);
    flags |= POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK;
  }
  ::posix_spawnattr_setflags(&s.attr, flags);
  // Output files are opened before the change of directory: their paths are this process's.
  if (o.stdout_file)
    ::posix_spawn_file_actions_addopen(&s.actions, STDOUT_FILENO, o.stdout_file->c_str(),
                                       O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (o.stderr_to_stdout)
    ::posix_spawn_file_actions_adddup2(&s.actions, STDOUT_FILENO, STDERR_FILENO);
  else if (o.stderr_file)
    ::posix_spawn_file_actions_addopen(&s.actions, STDERR_FILENO, o.stderr_file->c_str(),
                                       O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (!o.working_directory.empty())
    ::posix_spawn_file_actions_addchdir_np(&s.actions, o.working_directory.c_str());

  std::vector<std::string> env_storage;
  if (o.environment)
    env_storage = *o.environment;
  else
    for (char** e = environ; *e; ++e) env_storage.emplace_back(*e);
  if (o.die_with_parent)
    env_storage.push_back(std::string(parent_pid_variable) + "=" + std::to_string(::getpid()));
  std::vector<char*> args, envp;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  for (auto& e : env_storage) envp.push_back(e.data());
  envp.push_back(nullptr);

  pid_t pid = -1;
  // glibc reports a failed exec (not found, not executable) and failed file actions here.
  const int rc =
      ::posix_spawnp(&pid, program.c_str(), &s.actions, &s.attr, args.data(), envp.data());
  if (rc != 0) {
    std::string what;
    if (o.stdout_file) what += ", output to " + o.stdout_file->string();
    if (!o.working_directory.empty()) what += ", in " + o.working_directory.string();
    throw spawn_error(program, what.empty() ? "" : " (" + what.substr(2) + ")", rc);
  }
  process p;
  p.pid_ = pid;
  p.group_ = o.own_process_group;
  p.program_ = program;
  return p;
}

std::vector<std::string> environment_with(
    const std::vector<std::pair<std::string, std::string>>& overrides) {
  std::vector<std::string> out;
  for (char** e = environ; *e; ++e) {
    const std::string_view entry(*e);
    bool overridden = false;
    for (const auto& [name, value] : overrides)
      overridden = overridden || (entry.size() > name.size() && entry.starts_with(name) &&
                                  entry[name.size()] == '=');
    if (!overridden) out.emplace_back(entry);
  }
  for (const auto& [name, value] : overrides) out.push_back(name + "=" + value);
  return out;
}

int exit_code(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
           ::strsignal(WTERMSIG(status)) + ")";
  return "stopped (status " + std::to_string(status) + ")";
}

void apply_parent_death_signal() {
  const char* value = std::getenv(parent_pid_variable);
  if (!value) return;
  const pid_t parent = static_cast<pid_t>(std::atol(value));
  ::unsetenv(parent_pid_variable);  // not for this process's own children
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(126);  // the parent died before prctl took effect
}

}  // namespace busride::common
