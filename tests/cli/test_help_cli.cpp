// Every subcommand's --help ends with one example (issue 30), and the example runs as written:
// from an empty folder, with `busride` on the PATH, as a user would paste it.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
const std::string busride_bin = BUSRIDE_BINARY_DIR "/orchestrator/busride";

struct result {
  int code;
  std::string output;
};

result run_shell(const std::string& cmd) {
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The subcommands `busride --help` lists (CLI11: a "SUBCOMMANDS:" block of "  name  summary").
std::vector<std::string> subcommands() {
  const auto help = run_shell(busride_bin + " --help 2>&1").output;
  std::istringstream in(help);
  std::vector<std::string> names;
  bool listing = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("SUBCOMMANDS:", 0) == 0 || line.rfind("Subcommands:", 0) == 0) {
      listing = true;
      continue;
    }
    if (!listing) continue;
    if (line.rfind("  ", 0) != 0) break;
    std::istringstream words(line);
    std::string name;
    words >> name;
    names.push_back(name);
  }
  return names;
}

// The example that ends `busride NAME --help`: its last line, after an "Example:" line.
std::string example_of(const std::string& name, std::string& help) {
  help = run_shell(busride_bin + " " + name + " --help 2>&1").output;
  std::vector<std::string> lines;
  std::istringstream in(help);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  if (lines.size() < 2 || lines[lines.size() - 2] != "Example:") return "";
  const std::string last = lines.back();
  return last.rfind("  ", 0) == 0 ? last.substr(2) : "";
}

TEST(help_cli, every_subcommand_lists_an_example_of_itself) {
  const auto names = subcommands();
  ASSERT_GE(names.size(), 10u) << "could not read the subcommands of busride --help";
  for (const auto& name : names) {
    std::string help;
    const auto example = example_of(name, help);
    EXPECT_EQ(example.rfind("busride " + name + " ", 0) == 0 ||
                  example.find(" busride " + name + " ") != std::string::npos,
              true)
        << name << ": its --help does not end with an example of it:\n"
        << help;
  }
}

// Examples not run here, and why: each still must exist (above).
const std::set<std::string> not_run = {
    "discovery-server",  // serves on the host its network profile names (a lab of namespaces)
    "fem-modes",         // a minute of CalculiX: test_fe_body runs the same solve
};

TEST(help_cli, every_example_runs_as_written_from_an_empty_folder) {
  const auto names = subcommands();
  ASSERT_GE(names.size(), 10u);
  const fs::path root = fs::temp_directory_path() / ("busride-help-" + std::to_string(::getpid()));
  fs::create_directories(root / "bin");
  fs::create_symlink(busride_bin, root / "bin" / "busride");
  for (const auto& name : names) {
    if (not_run.count(name)) continue;
    std::string help;
    const auto example = example_of(name, help);
    ASSERT_FALSE(example.empty()) << name << ":\n" << help;
    const fs::path dir = root / name;
    fs::create_directories(dir);
    // The example as a user pastes it into bash (its last command's status, after what it put
    // in the background); `timeout` bounds a hang.
    const auto r = run_shell(
        "cd " + quoted(dir.string()) + " && PATH=" + quoted((root / "bin").string()) +
        ":\"$PATH\" timeout 300 bash -c " + quoted(example + "\nrc=$?; wait; exit $rc") + " 2>&1");
    EXPECT_EQ(r.code, 0) << name << ": " << example << "\n" << r.output;
  }
  std::error_code ec;
  fs::remove_all(root, ec);
}

}  // namespace
