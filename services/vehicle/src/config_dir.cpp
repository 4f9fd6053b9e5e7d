#include "busride/vehicle/config_dir.hpp"

#include "busride/common/config_dir.hpp"

namespace busride::vehicle {

std::string config_dir() {
  return common::config_dir().string();
}

}  // namespace busride::vehicle
