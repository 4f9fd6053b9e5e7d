// busride: co-simulation of coach ride vibration and its ISO 2631-1 rating.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <map>

#include "busride/common/error.hpp"
#include "busride/common/process.hpp"
#include "cli/command.hpp"

namespace busride::cli {
std::vector<command>& commands() {
  static std::vector<command> all;
  return all;
}
}  // namespace busride::cli

int main(int argc, char** argv) {
  // A component started by `busride run` dies with its orchestrator (process.hpp).
  busride::common::apply_parent_death_signal();
  using namespace busride::cli;
  CLI::App app{"busride: coach ride-vibration co-simulation rated per ISO 2631-1"};
  app.require_subcommand(1);
  // The version and the commit the build was configured from (CMakeLists.txt: git describe).
  app.set_version_flag(
      "--version", std::string("busride " BUSRIDE_VERSION " (commit " BUSRIDE_GIT_DESCRIBE ")"));
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));

  auto& all = commands();
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<CLI::App*, runner> runners;
  for (auto& cmd : all) {
    CLI::App* sub = app.add_subcommand(cmd.name, cmd.summary);
    runners[sub] = cmd.setup(*sub);
    sub->footer("\nExample:\n  " + cmd.example);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : exit_bad_input;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("%^[%l]%$ %v");
  // Logs go to stderr so stdout stays clean for tables, CSV and JSON.
  spdlog::default_logger()->sinks().clear();
  spdlog::default_logger()->sinks().push_back(
      std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  for (auto* sub : app.get_subcommands()) {
    try {
      const int code = runners.at(sub)();
      // Tables, CSV and JSON on standard output are results too: a full disk or a closed pipe
      // there is a failure, not a success.
      std::cout.flush();
      if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout))
        throw std::runtime_error(std::string("standard output: write failed (") +
                                 std::strerror(errno ? errno : EIO) + ")");
      return code;
    } catch (const busride::common::input_error& e) {
      std::cerr << "busride " << sub->get_name() << ": error: " << e.what() << "\n";
      return exit_bad_input;
    } catch (const std::exception& e) {
      std::cerr << "busride " << sub->get_name() << ": error: " << e.what() << "\n";
      return exit_failure;
    }
  }
  return exit_failure;
}
