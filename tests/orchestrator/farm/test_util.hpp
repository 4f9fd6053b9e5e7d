#pragma once
// Helpers of the orchestrator tests: temporary folders, small studies, running `busride`.
#include <filesystem>
#include <string>
#include <vector>

#include "busride/farm/study.hpp"

namespace busride::test {

// A fresh folder under the temp dir, removed by the destructor.
struct temp_dir {
  explicit temp_dir(const std::string& tag);
  ~temp_dir();
  std::filesystem::path path;
};

std::string read_file(const std::filesystem::path& path);
void write_file(const std::filesystem::path& path, const std::string& text);

// Path of the busride executable of this build.
std::filesystem::path busride_exe();
// True when this build of busride has the subcommand (e.g. "run").
bool busride_has(const std::string& subcommand);

// Runs `args` (argv[0] is the program) with extra environment; returns the exit status
// (WEXITSTATUS, or 128 + signal), stdout+stderr in `output`.
int run_process(const std::vector<std::string>& args, std::string& output,
                const std::vector<std::string>& extra_env = {});

}  // namespace busride::test
