#include "test_util.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace busride::test {
namespace fs = std::filesystem;

temp_dir::temp_dir(const std::string& tag) {
  path = fs::temp_directory_path() /
         ("busride-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(std::rand()));
  fs::remove_all(path);
  fs::create_directories(path);
}
temp_dir::~temp_dir() {
  std::error_code ec;
  fs::remove_all(path, ec);
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

fs::path busride_exe() {
  return fs::path(BUSRIDE_BINARY_DIR) / "orchestrator" / "busride";
}

bool busride_has(const std::string& subcommand) {
  std::string out;
  run_process({busride_exe().string(), "--help"}, out);
  // CLI11 lists subcommands as "  <name>   <summary>" lines.
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    const auto first = line.find_first_not_of(' ');
    if (first == std::string::npos || first == 0) continue;
    if (line.compare(first, subcommand.size(), subcommand) == 0 &&
        (line.size() == first + subcommand.size() || line[first + subcommand.size()] == ' '))
      return true;
  }
  return false;
}

int run_process(const std::vector<std::string>& args, std::string& output,
                const std::vector<std::string>& extra_env) {
  int pipe_fd[2];
  if (::pipe(pipe_fd) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(pipe_fd[1], 1);
    ::dup2(pipe_fd[1], 2);
    ::close(pipe_fd[0]);
    ::close(pipe_fd[1]);
    for (const auto& e : extra_env) ::putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(pipe_fd[1]);
  output.clear();
  std::array<char, 4096> buf;
  ssize_t n;
  while ((n = ::read(pipe_fd[0], buf.data(), buf.size())) > 0)
    output.append(buf.data(), static_cast<std::size_t>(n));
  ::close(pipe_fd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace busride::test
