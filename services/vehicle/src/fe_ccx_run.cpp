#include <sys/wait.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "busride/common/error.hpp"
#include "busride/common/process.hpp"
#include "busride/common/text_config.hpp"
#include "busride/vehicle/fe_body.hpp"

namespace busride::vehicle::fem {
namespace {

using common::input_error;
namespace fs = std::filesystem;

// A temporary folder removed with everything in it when the object goes.
class temp_dir {
 public:
  temp_dir() {
    std::string pattern = (fs::temp_directory_path() / "busride-ccx-XXXXXX").string();
    if (!mkdtemp(pattern.data()))
      throw input_error(pattern,
                        std::string("cannot create a temporary folder: ") + std::strerror(errno));
    path_ = pattern;
  }
  ~temp_dir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  temp_dir(const temp_dir&) = delete;
  temp_dir& operator=(const temp_dir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string tail_of(const fs::path& file, std::size_t lines) {
  std::ifstream in(file);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string out;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i)
    out += "\n  " + all[i];
  return out;
}

}  // namespace

std::string run_ccx(const std::string& deck_text, const std::string& job,
                    const fs::path& keep_dir) {
  return run_ccx_outputs(deck_text, job, {"dat"}, keep_dir).at("dat");
}

std::map<std::string, std::string> run_ccx_outputs(const std::string& deck_text,
                                                   const std::string& job,
                                                   const std::vector<std::string>& extensions,
                                                   const fs::path& keep_dir) {
  const temp_dir dir;
  const fs::path inp = dir.path() / (job + ".inp");
  {
    std::ofstream out(inp);
    out << deck_text;
    out.close();
    if (!out) throw input_error(inp.string(), "cannot write the CalculiX deck");
  }
  const char* env = std::getenv("BUSRIDE_CCX");
  const std::string ccx = env && *env ? env : "ccx";
  const fs::path log = dir.path() / (job + ".log");
  common::spawn_options o;
  o.stdout_file = log;
  o.stderr_to_stdout = true;
  o.working_directory = dir.path();
  // One thread: the machine is shared, and the decks are small.
  o.environment =
      common::environment_with({{"OMP_NUM_THREADS", "1"}, {"CCX_NPROC_EQUATION_SOLVER", "1"}});
  int status = 0;
  try {
    status = common::spawn({ccx, "-i", job}, o).wait();
  } catch (const std::runtime_error& e) {
    throw input_error(ccx, std::string("CalculiX not found (install calculix-ccx, or set "
                                       "BUSRIDE_CCX): ") +
                               e.what());
  }
  if (!keep_dir.empty()) {
    std::error_code ec;
    fs::create_directories(keep_dir, ec);
    for (const auto& entry : fs::directory_iterator(dir.path()))
      fs::copy(entry.path(), keep_dir / entry.path().filename(),
               fs::copy_options::overwrite_existing, ec);
  }
  const std::string tail = tail_of(log, 12);
  // Name the kept copy when there is one: the temporary folder is gone once this returns.
  const std::string shown_inp = (keep_dir.empty() ? inp : keep_dir / inp.filename()).string();
  const std::string shown_log = (keep_dir.empty() ? log : keep_dir / log.filename()).string();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw input_error(shown_inp,
                      "ccx failed (" +
                          (WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status))
                                               : "exit " + std::to_string(WEXITSTATUS(status))) +
                          "); the end of its log:" + tail);
  // ccx exits 0 after some input errors: its log says *ERROR.
  {
    std::ifstream in(log);
    int line_no = 0;
    for (std::string l; std::getline(in, l);) {
      ++line_no;
      if (l.find("*ERROR") != std::string::npos)
        throw input_error(common::location(shown_log, line_no, 1),
                          "ccx reported an error in " + shown_inp + ": " + l + tail);
    }
  }
  std::map<std::string, std::string> out;
  for (const auto& ext : extensions) {
    const fs::path file = dir.path() / (job + "." + ext);
    if (!fs::exists(file))
      throw input_error(shown_inp, "ccx wrote no ." + ext + " file; the end of its log:" + tail);
    out[ext] = common::read_text_file(file);
  }
  return out;
}
}  // namespace busride::vehicle::fem
