#include "busride/common/config_dir.hpp"

#include <cstdlib>
#include <system_error>

namespace busride::common {
namespace {

// Looked up once: the executable does not move while it runs.
std::filesystem::path installed_or_built() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed =
        (exe.parent_path() / BUSRIDE_INSTALLED_CONFIG_DIR).lexically_normal();
    if (fs::is_directory(installed / "dds", ec)) return installed;
  }
  return BUSRIDE_BUILD_CONFIG_DIR;
}

}  // namespace

std::filesystem::path config_dir() {
  if (const char* env = std::getenv("BUSRIDE_CONFIG_DIR"); env && *env) return env;
  static const std::filesystem::path dir = installed_or_built();
  return dir;
}

}  // namespace busride::common
