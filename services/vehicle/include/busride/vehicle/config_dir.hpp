#pragma once
#include <string>

namespace busride::vehicle {

// Directory of the shipped presets: common::config_dir() (env BUSRIDE_CONFIG_DIR first).
std::string config_dir();

}  // namespace busride::vehicle
