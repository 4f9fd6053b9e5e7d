#include "busride/vehicle/config_dir.hpp"

#include <cstdlib>

#ifndef BUSRIDE_CONFIG_DIR
#define BUSRIDE_CONFIG_DIR "configs"
#endif

namespace busride::vehicle {

std::string config_dir() {
  if (const char* env = std::getenv("BUSRIDE_CONFIG_DIR"); env && *env) return env;
  return BUSRIDE_CONFIG_DIR;
}

}  // namespace busride::vehicle
