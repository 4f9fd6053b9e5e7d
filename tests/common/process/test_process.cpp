// common::spawn: exit codes, output redirection, working directory, environment, no shell, a
// clear error for a program that cannot start, and the RAII of process.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "busride/common/process.hpp"

namespace fs = std::filesystem;
namespace common = busride::common;
using namespace std::chrono_literals;

namespace {

fs::path scratch() {
  static const fs::path dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("busride-test-process-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

struct scratch_cleanup : ::testing::Environment {
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratch(), ec);
  }
};
[[maybe_unused]] const auto* const cleanup =
    ::testing::AddGlobalTestEnvironment(new scratch_cleanup);

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool alive(pid_t pid) {
  return ::kill(pid, 0) == 0;
}

}  // namespace

TEST(process, true_and_false_give_their_exit_codes) {
  EXPECT_EQ(common::exit_code(common::spawn({"true"}).wait()), 0);
  EXPECT_EQ(common::exit_code(common::spawn({"false"}).wait()), 1);
  const int status = common::spawn({"sh", "-c", "exit 7"}).wait();
  EXPECT_EQ(common::exit_code(status), 7);
  EXPECT_EQ(common::describe_status(status), "exited with status 7");
}

TEST(process, output_goes_to_the_files_given) {
  const auto out = scratch() / "out.txt", err = scratch() / "err.txt";
  common::spawn_options o;
  o.stdout_file = out;
  o.stderr_file = err;
  EXPECT_EQ(common::spawn({"sh", "-c", "echo to-out; echo to-err >&2"}, o).wait(), 0);
  EXPECT_EQ(slurp(out), "to-out\n");
  EXPECT_EQ(slurp(err), "to-err\n");

  common::spawn_options merged;
  merged.stdout_file = out;  // truncated again
  merged.stderr_to_stdout = true;
  EXPECT_EQ(common::spawn({"sh", "-c", "echo one; echo two >&2"}, merged).wait(), 0);
  EXPECT_EQ(slurp(out), "one\ntwo\n");

  common::spawn_options discard;
  discard.stdout_file = "/dev/null";
  EXPECT_EQ(common::spawn({"echo", "nothing to see"}, discard).wait(), 0);
}

TEST(process, an_argument_is_never_interpreted_by_a_shell) {
  const auto out = scratch() / "args.txt";
  const auto marker = scratch() / "injected";
  common::spawn_options o;
  o.stdout_file = out;
  const std::string odd = "a b; touch " + marker.string() + " $HOME `id` \"q\" *";
  EXPECT_EQ(common::spawn({"printf", "[%s]\\n", odd, "two words"}, o).wait(), 0);
  EXPECT_EQ(slurp(out), "[" + odd + "]\n[two words]\n");
  EXPECT_FALSE(fs::exists(marker));
}

TEST(process, working_directory_and_environment) {
  const auto out = scratch() / "cwd.txt";
  common::spawn_options o;
  o.stdout_file = out;  // a path of this process: opened before the change of directory
  o.working_directory = "/";
  o.environment = std::vector<std::string>{"BUSRIDE_PROCESS_TEST=given"};
  EXPECT_EQ(common::spawn({"/bin/sh", "-c", "pwd; echo \"$BUSRIDE_PROCESS_TEST\""}, o).wait(), 0);
  EXPECT_EQ(slurp(out), "/\ngiven\n");

  ::setenv("BUSRIDE_PROCESS_TEST", "inherited", 1);
  common::spawn_options inherit;
  inherit.stdout_file = out;
  EXPECT_EQ(common::spawn({"sh", "-c", "echo \"$BUSRIDE_PROCESS_TEST\""}, inherit).wait(), 0);
  ::unsetenv("BUSRIDE_PROCESS_TEST");
  EXPECT_EQ(slurp(out), "inherited\n");
}

TEST(process, environment_with_replaces_and_adds_variables) {
  ::setenv("BUSRIDE_PROCESS_A", "old", 1);
  ::setenv("BUSRIDE_PROCESS_AB", "kept", 1);
  const auto env = common::environment_with({{"BUSRIDE_PROCESS_A", "new"}, {"BUSRIDE_X", "1"}});
  ::unsetenv("BUSRIDE_PROCESS_A");
  ::unsetenv("BUSRIDE_PROCESS_AB");
  const auto count = [&](const std::string& entry) {
    return std::count(env.begin(), env.end(), entry);
  };
  EXPECT_EQ(count("BUSRIDE_PROCESS_A=old"), 0);
  EXPECT_EQ(count("BUSRIDE_PROCESS_A=new"), 1);
  EXPECT_EQ(count("BUSRIDE_PROCESS_AB=kept"), 1);
  EXPECT_EQ(count("BUSRIDE_X=1"), 1);
}

TEST(process, a_program_that_cannot_start_is_a_clear_error) {
  try {
    common::spawn({"/nonexistent/busride-no-such-program", "x"});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/nonexistent/busride-no-such-program"), std::string::npos) << what;
    EXPECT_NE(what.find("No such file"), std::string::npos) << what;
  }
  EXPECT_THROW(common::spawn({"busride-no-such-program-on-path"}), std::runtime_error);
  common::spawn_options o;
  o.working_directory = "/nonexistent-dir";
  EXPECT_THROW(common::spawn({"true"}, o), std::runtime_error);
}

TEST(process, a_child_not_waited_for_is_killed_and_reaped) {
  pid_t pid = -1;
  {
    auto p = common::spawn({"sleep", "30"});
    pid = p.pid();
    ASSERT_TRUE(alive(pid));
    EXPECT_FALSE(p.wait_for(50ms));
  }
  // Reaped: the pid is no child of ours any more (not even a zombie).
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, WNOHANG), -1);
  EXPECT_EQ(errno, ECHILD);
}

TEST(process, terminate_and_kill_reach_its_process_group) {
  common::spawn_options o;
  o.own_process_group = true;
  auto p = common::spawn({"sh", "-c", "sleep 30 & wait"}, o);
  const pid_t group = p.pid();
  EXPECT_EQ(::getpgid(group), group);
  const int status = p.terminate(2s);
  EXPECT_TRUE(WIFSIGNALED(status)) << common::describe_status(status);
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_FALSE(p.running());
  // The group's other member (the sleep, now init's child) got the SIGTERM too.
  const auto deadline = std::chrono::steady_clock::now() + 2s;
  while (::kill(-group, 0) == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(10ms);
  EXPECT_NE(::kill(-group, 0), 0);
}

TEST(process, release_hands_the_pid_over) {
  auto p = common::spawn({"true"});
  const pid_t pid = p.release();
  EXPECT_FALSE(p.running());
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_EQ(common::exit_code(status), 0);
}
