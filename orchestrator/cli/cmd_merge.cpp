// busride merge DIR... --out DIR: combine the output folders of a sharded sweep.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "busride/farm/sweep.hpp"
#include "cli/command.hpp"

namespace busride::cli {
namespace {

struct merge_cli {
  std::vector<std::string> dirs;
  std::string out;
  bool no_report = false;
};

runner setup(CLI::App& app) {
  auto o = std::make_shared<merge_cli>();
  app.add_option("dirs", o->dirs, "output folders of `busride sweep --shard i/N`")->required();
  app.add_option("--out,-o", o->out, "merged output folder")->required();
  app.add_flag("--no-report", o->no_report, "skip report.html");
  return [o] {
    std::vector<std::filesystem::path> dirs(o->dirs.begin(), o->dirs.end());
    const auto results = orchestration::merge_results(dirs, o->out, !o->no_report);
    const orchestration::results_layout layout{o->out};
    std::cout << fmt::format("merged {} folder(s): {} of {} scenarios have results\n", dirs.size(),
                             results.complete(), results.scenarios());
    for (const auto& m : results.missing()) std::cerr << "missing: " << m << "\n";
    std::cout << "results: " << layout.results_csv().string() << "\n";
    if (!o->no_report) std::cout << "report: " << layout.report_html().string() << "\n";
    return results.missing_size() ? exit_failure : exit_ok;
  };
}

const registration reg{
    "merge", "merge the output folders of a sharded sweep", setup,
    "busride sweep --executor in-process --shard 1/2 --out s1 && busride sweep --executor "
    "in-process --shard 2/2 --out s2 && busride merge s1 s2 --out all"};

}  // namespace
}  // namespace busride::cli
