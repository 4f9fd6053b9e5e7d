#pragma once
// A program a test or benchmark starts as a child process: its output to a file, a wait with a
// deadline after which it is killed, so nothing a test starts outlives it.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace busride::test {

struct child {
  pid_t pid = -1;
  std::filesystem::path log;  // stdout + stderr (empty: inherited)
};

// Starts `argv` (argv[0] looked up in PATH) with its standard output and error in `log`.
inline child spawn(std::vector<std::string> argv, const std::filesystem::path& log) {
  std::vector<char*> c;
  for (auto& a : argv) c.push_back(a.data());
  c.push_back(nullptr);
  std::fflush(stdout);  // or the child repeats what this process buffered
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!log.empty()) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd < 0) ::_exit(126);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::execvp(c[0], c.data());
    ::_exit(127);
  }
  return {pid, log};
}

// Exit code (or 128 + signal); -1 after the timeout (the child is then killed).
inline int wait_for(const child& ch, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    int status = 0;
    if (::waitpid(ch.pid, &status, WNOHANG) == ch.pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(ch.pid, SIGKILL);
      ::waitpid(ch.pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace busride::test
