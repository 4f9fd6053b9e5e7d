#pragma once
// Where the shipped configuration files are (presets, seat layouts, occupants, roads, studies,
// networks and the loopback-only DDS profiles), for a build tree and an installed busride alike.
#include <filesystem>

namespace busride::common {

// In order: $BUSRIDE_CONFIG_DIR; <prefix>/share/busride/configs beside an installed executable
// (<prefix>/bin/<exe>, `cmake --install`), so that it works from any folder; else the source
// tree's configs/ (a build tree's executables).
std::filesystem::path config_dir();

}  // namespace busride::common
