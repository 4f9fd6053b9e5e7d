// busride's own importer (--occupant FILE.fmu) reads busride's exported occupant FMU: the chain
// with the FMU as occupant model gives the data-file model's columns.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "busride/chain/chain.hpp"
#include "busride/fmu/export.hpp"

namespace {
namespace fs = std::filesystem;

TEST(fmu_reimport, importer_runs_the_exported_occupant_as_the_data_file_model) {
  busride::common::scenario s;
  s.id = "reimport";
  s.seats = {"row3"};
  s.speed_kmh = 36.0;
  s.duration_ns = busride::common::ns_per_second / 2;
  s.road.mutable_iso8608()->set_road_class("C");
  const auto file =
      fs::temp_directory_path() / ("busride-reimport-" + std::to_string(::getpid()) + ".fmu");
  busride::fmu::export_fmu(s, "occupant", file);
  const auto data_file = busride::orchestration::run_in_process(s);
  s.occupant = file.string();
  const auto imported = busride::orchestration::run_in_process(s);
  fs::remove(file);
  ASSERT_EQ(imported.names, data_file.names);
  ASSERT_EQ(imported.rows(), data_file.rows());
  double worst_all = 0;
  for (std::size_t c = 0; c < data_file.columns(); ++c) {
    double peak = 0, worst = 0;
    for (std::size_t r = 0; r < data_file.rows(); ++r) {
      peak = std::max(peak, std::abs(data_file.at(r, c)));
      worst = std::max(worst, std::abs(imported.at(r, c) - data_file.at(r, c)));
    }
    ASSERT_GT(peak, 0.0) << data_file.names[c];
    EXPECT_LE(worst / peak, 1e-12) << data_file.names[c];
    worst_all = std::max(worst_all, worst / peak);
  }
  std::printf(
      "busride's importer on the exported occupant vs the data-file model: worst column "
      "error / peak %.3g\n",
      worst_all);
}

}  // namespace
