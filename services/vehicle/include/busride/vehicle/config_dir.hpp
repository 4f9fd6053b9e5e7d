#pragma once
#include <string>

namespace busride::vehicle {

// Directory of the shipped presets (env BUSRIDE_CONFIG_DIR overrides the build-time default).
std::string config_dir();

}  // namespace busride::vehicle
