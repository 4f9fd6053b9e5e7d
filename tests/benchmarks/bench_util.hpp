#pragma once
// What the process benchmarks share: the busride binary of this build, and the loopback-only DDS
// profiles for every participant they start (the network rule: nothing leaves loopback).
#include <cstdlib>
#include <string>

namespace busride::bench {

inline const std::string busride_exe = BUSRIDE_BINARY_DIR "/orchestrator/busride";

// Exports the shipped loopback profiles of configs/dds for this process and its children.
inline void use_loopback_profiles() {
  const std::string cfg = BUSRIDE_CONFIG_DIR "/dds/";
  ::setenv("CYCLONEDDS_URI", ("file://" + cfg + "cyclonedds-loopback.xml").c_str(), 1);
  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", (cfg + "fastdds-loopback.xml").c_str(), 1);
  ::setenv("FASTDDS_DEFAULT_PROFILES_FILE", (cfg + "fastdds-loopback.xml").c_str(), 1);
}

}  // namespace busride::bench
