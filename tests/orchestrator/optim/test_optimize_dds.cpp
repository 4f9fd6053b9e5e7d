// busride optimize --executor dds (issue 28): each evaluation's scenarios as component processes
// over DDS (loopback-only profiles) give the evaluations of the in-process executor.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_util.hpp"

namespace fs = std::filesystem;

namespace {

const char* seat_study = R"(
name: "seat-test"
sweeps {
  name: "s"
  roads { name: "bump" preset: "sine-bump" }
  speeds_kmh: [40, 60]
  seats: ["row3"]
  points: ["seat", "head"]
  vehicle: "county29"
  occupant: "source-4dof"
  duration_s: 2
  timeseries_speed_kmh: -1
}
)";

}  // namespace

TEST(optimize_dds, evaluations_equal_the_in_process_executor) {
  if (!busride::test::busride_has("run")) GTEST_SKIP() << "this build has no `busride run`";
  busride::test::temp_dir tmp("optim-dds");
  busride::test::write_file(tmp.path / "seat.textproto", seat_study);
  const auto exe = busride::test::busride_exe().string();
  std::string csv[2];
  const char* executors[2] = {"in-process", "dds"};
  for (int i = 0; i < 2; ++i) {
    const auto out = tmp.path / executors[i];
    std::string output;
    ASSERT_EQ(
        busride::test::run_process(
            {exe, "optimize", (tmp.path / "seat.textproto").string(), "--vary",
             "occupant.links[seat].stiffness_n_per_m=3000:15000", "--objective", "mean(head.a_w)",
             "--constraint", "max(seat.a_w)<=5", "--max-evals", "3", "--workers", "2", "--executor",
             executors[i], "--no-report", "--out", out.string()},
            output),
        0)
        << output;
    csv[i] = busride::test::read_file(out / "evaluations.csv");
  }
  EXPECT_EQ(csv[0], csv[1]);
  EXPECT_EQ(std::count(csv[0].begin(), csv[0].end(), '\n'), 4);
}

// calibrate --floor-from-csv: the recorded floor replayed at the seat (each evaluation a
// `busride run`) fits the seat damping that made the recording.
TEST(calibrate_dds, floor_from_csv_fits_the_seat_damping) {
  if (!busride::test::busride_has("run")) GTEST_SKIP() << "this build has no `busride run`";
  busride::test::temp_dir tmp("calibrate-dds");
  auto occupant =
      busride::test::read_file(fs::path(BUSRIDE_CONFIG_DIR) / "occupants/source-4dof.textproto");
  const auto at = occupant.find("damping_n_s_per_m: 900 ");
  ASSERT_NE(at, std::string::npos);
  occupant.replace(at, 23, "damping_n_s_per_m: 1100 ");
  busride::test::write_file(tmp.path / "truth.textproto", occupant);
  const auto exe = busride::test::busride_exe().string();
  const auto rec = (tmp.path / "rec.csv").string();
  std::string output;
  ASSERT_EQ(busride::test::run_process(
                {exe, "simulate", "--seats", "row3", "--duration-s", "1", "--occupant",
                 (tmp.path / "truth.textproto").string(), "--out", rec},
                output),
            0)
      << output;
  ASSERT_EQ(busride::test::run_process({exe,
                                        "calibrate",
                                        rec,
                                        "--map",
                                        "row3.seat.acc_z=row3.seat.acc_z",
                                        "--vary",
                                        "occupant.links[seat].damping_n_s_per_m=500:1500",
                                        "--seats",
                                        "row3",
                                        "--duration-s",
                                        "1",
                                        "--floor-from-csv",
                                        rec,
                                        "--floor-seat",
                                        "row3",
                                        "--max-evals",
                                        "8",
                                        "--json",
                                        "--out",
                                        (tmp.path / "fit").string()},
                                       output),
            0)
      << output;
  const auto j = nlohmann::json::parse(output.substr(output.find('{')));
  EXPECT_NEAR(j["parameters"][0]["value"].get<double>(), 1100, 11) << output;
  EXPECT_EQ(j["parameters"][0]["start"].get<double>(), 900);
}
