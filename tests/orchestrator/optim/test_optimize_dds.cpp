// busride optimize --executor dds (issue 28): each evaluation's scenarios as component processes
// over DDS (loopback-only profiles) give the evaluations of the in-process executor.
#include <gtest/gtest.h>

#include <algorithm>

#include "test_util.hpp"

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
