#pragma once
// Helpers of the multi-process runtime tests: start `busride` as a child with the loopback DDS
// profiles, wait for it with a deadline, read the CSVs it writes, find its processes in /proc.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"

namespace busride::test {

inline const std::string busride_exe = BUSRIDE_BINARY_DIR "/orchestrator/busride";

// The environment of scripts/dds-env.sh, set explicitly for every child (the network rule).
inline void use_loopback_profiles() {
  const std::string cfg = BUSRIDE_SOURCE_DIR "/configs/dds/";
  ::setenv("CYCLONEDDS_URI", ("file://" + cfg + "cyclonedds-loopback.xml").c_str(), 1);
  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", (cfg + "fastdds-loopback.xml").c_str(), 1);
  ::setenv("FASTDDS_DEFAULT_PROFILES_FILE", (cfg + "fastdds-loopback.xml").c_str(), 1);
}

// Scratch folders of this test program: kept when a test failed (their logs explain it),
// removed after a fully passing run.
inline std::vector<std::filesystem::path>& scratch_dirs() {
  static std::vector<std::filesystem::path> dirs;
  return dirs;
}
struct scratch_cleanup : ::testing::Environment {
  void TearDown() override {
    if (!::testing::UnitTest::GetInstance()->Passed()) return;
    std::error_code ec;
    for (const auto& d : scratch_dirs()) std::filesystem::remove_all(d, ec);
  }
};
inline ::testing::Environment* const scratch_cleanup_registered =
    ::testing::AddGlobalTestEnvironment(new scratch_cleanup);

inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("busride-rt-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  scratch_dirs().push_back(dir);
  return dir;
}

// Starts `argv` (argv[0] looked up in PATH) with the loopback profiles, output to `log`.
inline child start_command(std::vector<std::string> argv, const std::filesystem::path& log) {
  use_loopback_profiles();
  return spawn(std::move(argv), log);
}

inline child start(const std::vector<std::string>& args, const std::filesystem::path& log) {
  std::vector<std::string> argv{busride_exe};
  argv.insert(argv.end(), args.begin(), args.end());
  return start_command(std::move(argv), log);
}

// Runs busride to completion; returns the exit code, the log in `log_text`.
inline int run(const std::vector<std::string>& args, const std::filesystem::path& dir,
               std::string& log_text,
               std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  const auto ch = start(args, dir / "log.txt");
  const int rc = wait_for(ch, timeout);
  log_text = slurp(ch.log);
  return rc;
}

struct csv_table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
};

inline csv_table read_numeric_csv(const std::filesystem::path& p) {
  csv_table t;
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::stringstream h(line);
  for (std::string f; std::getline(h, f, ',');) t.header.push_back(f);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream r(line);
    for (std::string f; std::getline(r, f, ',');) row.push_back(std::strtod(f.c_str(), nullptr));
    t.rows.push_back(std::move(row));
  }
  return t;
}

// pids of live processes whose command line contains `needle` (e.g. a unique run id).
inline std::vector<pid_t> processes_with(const std::string& needle) {
  std::vector<pid_t> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const auto name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = slurp(e.path() / "cmdline");
    for (auto& ch : cmd)
      if (ch == '\0') ch = ' ';
    const std::string stat = slurp(e.path() / "stat");
    const auto close = stat.rfind(')');
    const bool zombie =
        close != std::string::npos && stat.size() > close + 2 && stat[close + 2] == 'Z';
    if (!zombie && cmd.find(needle) != std::string::npos) out.push_back(std::stoi(name));
  }
  return out;
}

inline pid_t component_pid(const std::string& run_id, const std::string& kind) {
  for (pid_t p : processes_with("--run " + run_id)) {
    std::string cmd = slurp("/proc/" + std::to_string(p) + "/cmdline");
    for (auto& ch : cmd)
      if (ch == '\0') ch = ' ';
    if (cmd.find(" component " + kind + " ") != std::string::npos) return p;
  }
  return -1;
}

}  // namespace busride::test
