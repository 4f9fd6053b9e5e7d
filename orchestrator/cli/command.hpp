#pragma once
// Subcommand registry of the `busride` tool. A subcommand file defines
//   static const busride::cli::registration reg{"name", "summary", setup, "example"};
// where setup(CLI::App& sub) adds options and sets sub.callback or returns a runner, and the
// example (the last lines of its --help) is one command line that runs as written from any
// folder (tests/cli/test_help_cli.cpp runs each).
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace busride::cli {

// A subcommand body: returns the process exit code. Options are bound by setup before it runs.
using runner = std::function<int()>;
using setup_fn = std::function<runner(CLI::App&)>;

struct command {
  std::string name;
  std::string summary;
  setup_fn setup;
  std::string example;  // "busride NAME ...": one shell command line
};

std::vector<command>& commands();

struct registration {
  registration(std::string name, std::string summary, setup_fn setup, std::string example) {
    commands().push_back(
        {std::move(name), std::move(summary), std::move(setup), std::move(example)});
  }
};

// Exit codes shared by every subcommand.
inline constexpr int exit_ok = 0;
inline constexpr int exit_failure = 1;    // run-time failure (a process died, a run failed)
inline constexpr int exit_bad_input = 2;  // bad configuration, CSV or command line

}  // namespace busride::cli
