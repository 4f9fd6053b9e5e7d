#include <fmt/format.h>

#include "busride/common/error.hpp"
#include "busride/common/text_config.hpp"
#include "busride/farm/sweep.hpp"

namespace busride::orchestration {
namespace fs = std::filesystem;

namespace {

// study.textproto of a sweep folder: "# source: <path>" then the Study in text format.
study load_stored_study(const fs::path& dir) {
  const results_layout layout{dir};
  if (!fs::exists(layout.study_file()))
    throw common::input_error(dir.string(), "not a sweep output folder (no study.textproto)");
  const std::string text = common::read_text_file(layout.study_file());
  std::string source = layout.study_file().string();
  if (text.starts_with("# source: ")) source = text.substr(10, text.find('\n') - 10);
  config::Study c;
  common::parse_text_config(text, layout.study_file().string(), c);
  // The original path resolves relative presets the way the sweep did.
  return study_from_config(c, source, text);
}

}  // namespace

config::Results merge_results(const std::vector<fs::path>& dirs, const fs::path& out, bool report) {
  if (dirs.empty()) throw common::input_error("merge", "no folders given");
  const std::string reference = common::read_text_file(results_layout{dirs.front()}.study_file());
  const study st = load_stored_study(dirs.front());
  for (const auto& d : dirs) {
    if (!fs::exists(results_layout{d}.study_file()))
      throw common::input_error(d.string(), "not a sweep output folder (no study.textproto)");
    if (common::read_text_file(results_layout{d}.study_file()) != reference)
      throw common::input_error(
          d.string(),
          "holds a different study than " + dirs.front().string() + " (study.textproto differs)");
  }
  const results_layout target{out};
  fs::create_directories(target.scenarios());
  write_file_atomically(target.study_file(), reference);
  for (const auto& d : dirs) {
    const results_layout source{d};
    if (fs::exists(target.root) && fs::equivalent(source.root, target.root)) continue;
    for (const auto& cell : st.scenarios) {
      if (!scenario_finished(source, cell)) continue;
      if (scenario_finished(target, cell)) continue;
      // Copy to a temporary, then rename: a merge interrupted half-way leaves no half folder.
      const fs::path tmp = target.scenarios() / (".tmp-merge-" + cell.spec.id);
      fs::remove_all(tmp);
      fs::copy(source.scenario(cell.spec.id), tmp, fs::copy_options::recursive);
      fs::remove_all(target.scenario(cell.spec.id));
      fs::rename(tmp, target.scenario(cell.spec.id));
    }
  }
  return write_outputs(st, target, {}, report);
}

}  // namespace busride::orchestration
