// `busride simulate` and `busride modes` as a user runs them: output format and bad input.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <sys/wait.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "skip_or_fail.hpp"

namespace {

const std::string busride_bin = BUSRIDE_BINARY_DIR "/orchestrator/busride";

struct result {
  int code;
  std::string output;  // stdout and stderr together
};

// A shell command line; its standard output is what the result holds.
result run_shell(const std::string& cmd) {
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

result run(const std::string& args) {
  return run_shell(busride_bin + " " + args + " 2>&1");
}

// A scratch folder removed when the test ends.
struct temp_dir {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("busride-cli-" + std::to_string(::getpid()) + "-" +
                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
  temp_dir() { std::filesystem::create_directories(path); }
  ~temp_dir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::filesystem::path operator/(const char* name) const { return path / name; }
};

TEST(simulate_cli, writes_time_and_seat_signals_in_si_units) {
  const temp_dir dir;
  const auto csv = dir / "ts.csv";
  const auto r =
      run("simulate --preset county29 --road sine-bump --speed-kmh 20 "
          "--seats front_passenger,row3 --duration-s 0.5 --rate-hz 1000 --out " +
          csv.string());
  ASSERT_EQ(r.code, 0) << r.output;
  // The summary table on stdout rates every body point of both seats.
  for (const char* row : {"front_passenger    head", "row3               chest"})
    EXPECT_NE(r.output.find(row), std::string::npos) << row << " missing in\n" << r.output;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("time_s,", 0), 0u) << header;
  for (const char* col :
       {"front_passenger.floor.acc_z", "front_passenger.seat.acc_z", "row3.head.acc_z",
        "row3.chest.acc_z", "row3.pelvis.acc_z", "row3.floor.z", "row3.seat.force_z"})
    EXPECT_NE(header.find(col), std::string::npos) << col << " missing in " << header;
  int rows = 0;
  std::string line, last;
  while (std::getline(in, line)) ++rows, last = line;
  EXPECT_EQ(rows, 501);  // t = 0 .. 0.5 s inclusive at 1 kHz
  EXPECT_EQ(last.rfind("0.500000000,", 0), 0u) << last;
}

// The source study's own vehicle runs as shipped: its seat layout has the two seats the study
// surveyed, at the coordinates county29's layout gives them, so it rides them the same.
TEST(simulate_cli, the_source_appendix_preset_runs_with_no_other_option) {
  const temp_dir dir;
  const auto own = dir / "own.csv", county = dir / "county.csv";
  const auto r = run("simulate --preset source-appendix --duration-s 0.5 --out " + own.string());
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_EQ(run("simulate --preset source-appendix --seat-layout county29 --duration-s 0.5 --out " +
                county.string())
                .code,
            0);
  std::ifstream a(own), b(county);
  const std::string got((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  const std::string want((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
  EXPECT_GT(got.size(), 1000u);
  EXPECT_TRUE(got == want) << "source-appendix's own layout rides its seats differently";
}

// `sweep --preset` puts every sweep of a study on one vehicle, with that vehicle's own seat
// layout: a county29 study swept with --preset source-appendix gives the results of the same
// study written for source-appendix (only the study's name for itself differs).
TEST(sweep_cli, the_preset_option_runs_a_study_on_the_source_appendix_vehicle) {
  const temp_dir dir;
  const auto write_study = [&](const char* name, const std::string& vehicle) {
    std::ofstream(dir / name) << "name: \"s\"\nsweeps { name: \"g\" roads { name: \"hump\" preset: "
                                 "\"sine-bump\" } speeds_kmh: [30] seats: [\"front_passenger\", "
                                 "\"row3\"] vehicle: \""
                              << vehicle << "\" duration_s: 0.5 }\n";
  };
  write_study("county.textproto", "county29");
  write_study("own.textproto", "source-appendix");
  const std::string opts = " --executor in-process --workers 1 --no-report --progress none --out ";
  const auto r = run("sweep " + (dir / "county.textproto").string() + " --preset source-appendix" +
                     opts + (dir / "swapped").string());
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_EQ(run("sweep " + (dir / "own.textproto").string() + opts + (dir / "own").string()).code,
            0);
  const auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const auto got = slurp(dir / "swapped" / "results.csv");
  EXPECT_NE(got.find(",source-appendix,"), std::string::npos) << got.substr(0, 400);
  EXPECT_EQ(got.find(",county29,"), std::string::npos);
  EXPECT_TRUE(got == slurp(dir / "own" / "results.csv"));

  const auto bad = run("sweep " + (dir / "county.textproto").string() + " --preset no_such_coach" +
                       opts + (dir / "bad").string());
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("no_such_coach"), std::string::npos) << bad.output;
}

TEST(simulate_cli, bad_options_exit_2_and_name_what_is_wrong) {
  const temp_dir dir;
  const auto csv = (dir / "ts.csv").string();
  const std::string base = "simulate --road sine-bump --out " + csv + " ";
  struct bad_case {
    std::string args;
    std::string expect;
  };
  for (const auto& c : std::vector<bad_case>{
           {"--seats row3,nosuch_seat --duration-s 0.1", "nosuch_seat"},
           {"--speed-kmh -5 --duration-s 0.1", "speed_kmh"},
           {"--speed-kmh 0 --duration-s 0.1", "speed_kmh"},
           {"--rate-hz 0 --duration-s 0.1", "rate"},
           {"--preset no_such_preset --duration-s 0.1", "no_such_preset"},
           {"--integrator euler --duration-s 0.1", "integrator"},
           {"--duration-s 0.0001", "shorter than one step"},
           {"--duration-s 1e9", "longer than the longest run"},  // once: std::bad_alloc
           {"--duration-s 1e12", "below 9.2e9 s"},
           {"--seats row3,row3 --duration-s 0.1", "seat 'row3' is given twice"},
           // Rates the ISO 2631-1 weighting filters cannot take: refused before the run.
           {"--rate-hz 7 --duration-s 1", "--rate-hz: 7 Hz is outside"},
           {"--rate-hz 20000 --duration-s 0.1", "250 Hz to 10000 Hz"},
       }) {
    const auto r = run(base + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(csv)) << c.args << ": wrote " << csv;
  }
}

// `run` refuses the same rate and a repeated seat before it starts any process (no DDS at all).
TEST(simulate_cli, run_refuses_a_rate_the_rating_cannot_take_before_it_starts) {
  const temp_dir dir;
  const auto out = (dir / "run").string();
  for (const char* bad : {"--rate-hz 7", "--seats row3,row3"}) {
    const auto r = run("run --road sine-bump --duration-s 1 " + std::string(bad) + " --out " + out);
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.output;
    EXPECT_EQ(r.output.find("spawn"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << bad << ": made " << out;
  }
}

// The numbers on a table line after its first `skip` words.
std::vector<double> numbers_after(const std::string& line, std::size_t skip) {
  std::istringstream in(line);
  std::string word;
  for (std::size_t i = 0; i < skip; ++i) in >> word;
  std::vector<double> out;
  for (double v; in >> v;) out.push_back(v);
  return out;
}

// The line of `text` that starts with `prefix` ("" if none).
std::string line_starting(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(prefix, 0) == 0) return line;
  return "";
}

// Issue 30: the floor's line once printed a_w 0.0000 (a figure the floor does not have). Now it
// prints the floor's own a_wz, a_wx, a_wy and vector sums, as `evaluate` of the same CSV does.
TEST(simulate_cli, the_floor_line_holds_the_figures_evaluate_gives_for_the_csv) {
  const temp_dir dir;
  const auto csv = (dir / "h.csv").string();
  const auto sim = run_shell(busride_bin + " simulate --seats row3 --duration-s 2 --out " + csv +
                             " 2>/dev/null");
  ASSERT_EQ(sim.code, 0) << sim.output;
  const auto floor_line = line_starting(sim.output, "row3               floor ");
  ASSERT_FALSE(floor_line.empty()) << sim.output;
  const auto f = numbers_after(floor_line, 2);  // a_wz a_wx a_wy a_v_comfort a_v_health
  ASSERT_EQ(f.size(), 5u) << floor_line;
  EXPECT_GT(f[0], 0.1) << floor_line;  // the vertical floor moves: never 0
  const auto ev = run_shell(busride_bin + " evaluate " + csv + " 2>/dev/null");
  ASSERT_EQ(ev.code, 0) << ev.output;
  // evaluate prints 4 significant digits, simulate 4 decimals.
  auto near = [](double a, double b) { return std::abs(a - b) <= 6e-5 + 6e-4 * std::abs(b); };
  int i = 0;
  for (const char* axis : {"z", "x", "y"}) {
    const auto line = line_starting(ev.output, std::string("row3.floor.acc_") + axis + " ");
    ASSERT_FALSE(line.empty()) << ev.output;
    const auto e = numbers_after(line, 2);  // channel, W; then a_w ...
    ASSERT_FALSE(e.empty()) << line;
    EXPECT_PRED2(near, f[i++], e[0]) << axis << ": " << floor_line << "\n" << line;
  }
  const auto sum = line_starting(ev.output, "vector sum row3.floor.acc_*");
  ASSERT_FALSE(sum.empty()) << ev.output;
  const auto comfort = sum.find("comfort a_v "), health = sum.find("health a_v ");
  ASSERT_NE(comfort, std::string::npos) << sum;
  ASSERT_NE(health, std::string::npos) << sum;
  EXPECT_PRED2(near, f[3], std::stod(sum.substr(comfort + 12))) << floor_line << "\n" << sum;
  EXPECT_PRED2(near, f[4], std::stod(sum.substr(health + 11))) << floor_line << "\n" << sum;
}

// The CSV streams as the chain computes it: to a file or, with --out -, to standard output, with
// the same bytes either way; a full disk is an error, not a success.
TEST(simulate_cli, streams_the_same_csv_to_a_file_and_to_standard_output) {
  const temp_dir dir;
  const std::string scenario =
      "simulate --road iso8608 --speed-kmh 60 --seats row3 --duration-s 1.5 --rate-hz 500 ";
  const auto file = dir / "ts.csv";
  const auto piped = dir / "piped.csv";
  ASSERT_EQ(run(scenario + "--out " + file.string()).code, 0);
  const auto r = run_shell(busride_bin + " " + scenario + "--out - 2>/dev/null >" + piped.string());
  ASSERT_EQ(r.code, 0) << r.output;
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  const auto a = slurp(file), b = slurp(piped);
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 1 + 751);  // header + t = 0 .. 1.5 s
  EXPECT_EQ(a, b);
  EXPECT_FALSE(std::filesystem::exists(file.string() + ".partial"));
}

TEST(simulate_cli, a_full_disk_fails_with_the_write_error) {
  // Standard error into the pipe, standard output (the CSV) into the full device.
  const auto r = run_shell(busride_bin +
                           " simulate --road iso8608 --seats row3 --duration-s 2 --rate-hz 1000 "
                           "--out - 2>&1 >/dev/full");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("standard output: write failed"), std::string::npos) << r.output;
}

bool is_character_device(const char* path) {
  struct stat st {};
  return ::stat(path, &st) == 0 && S_ISCHR(st.st_mode);
}

TEST(simulate_cli, an_output_path_that_is_a_full_device_fails_and_stays_a_device) {
  // --out naming a device writes to it in place: /dev/full must give ENOSPC, never be replaced
  // by a renamed regular file.
  BUSRIDE_SKIP_OR_FAIL_IF(
      is_character_device("/dev/full") ? "" : "/dev/full is not a character device here");
  const auto r = run("simulate --road sine-bump --seats row3 --duration-s 1 --out /dev/full");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("/dev/full: write failed: No space left on device"), std::string::npos)
      << r.output;
  EXPECT_TRUE(is_character_device("/dev/full")) << "simulate replaced /dev/full";
}

TEST(simulate_cli, json_on_a_full_standard_output_is_a_failure) {
  temp_dir dir;
  const auto csv = dir.path / "run.csv";
  ASSERT_EQ(run("simulate --road sine-bump --seats row3 --duration-s 1 --out " + csv.string()).code,
            0);
  const auto r = run_shell(busride_bin + " evaluate " + csv.string() + " --json 2>&1 >/dev/full");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("standard output: write failed"), std::string::npos) << r.output;
}

TEST(simulate_cli, an_overflowing_value_is_refused_with_file_line_and_column) {
  temp_dir dir;
  const auto csv = dir.path / "huge.csv";
  {
    std::ofstream out(csv);
    out << "time_s,row3.head.acc_z\n";
    for (int i = 0; i < 2000; ++i)
      out << i / 1000.0 << "," << (i == 700 ? "-1e308" : "0.5") << "\n";
  }
  const auto r = run("evaluate " + csv.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(csv.string() + ":702:2:"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("nan"), std::string::npos) << r.output;
}

// Issue 14: an extreme (valid) road drives the body response beyond any rating. The run fails
// naming the seat, point and figure instead of printing inf (a 1e150 m sine: a_w is finite but
// VDV's 4th power overflows; 1e300 m: everything does).
TEST(simulate_cli, a_response_beyond_any_rating_fails_by_name_instead_of_printing_inf) {
  temp_dir dir;
  for (const char* amplitude : {"1e150", "1e300"}) {
    const auto r = run("simulate --road sine --amplitude-m " + std::string(amplitude) +
                       " --seats row3 --duration-s 0.5 --out " + (dir / "x.csv").string());
    EXPECT_EQ(r.code, 1) << amplitude << ": " << r.output;
    EXPECT_NE(r.output.find("seat 'row3' point 'seat'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("is not finite"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find(" inf "), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("nan"), std::string::npos) << r.output;
  }
}

// --states: the generalized coordinates and velocities, named by body and DOF. Each velocity is
// the time derivative of its coordinate (central differences agree to O(h²); a random road with
// independent tracks moves every DOF), and `analyze`
// correlates them (the source study's table 3.10).
TEST(simulate_cli, states_are_the_generalized_coordinates_and_their_rates) {
  const temp_dir dir;
  const auto csv = dir / "states.csv";
  const auto r =
      run("simulate --preset county29 --road random --speed-kmh 40 --seats row3 "
          "--duration-s 2 --rate-hz 1000 --states --out " +
          csv.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  std::vector<std::string> names;
  std::stringstream hs(header);
  for (std::string f; std::getline(hs, f, ',');) names.push_back(f);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<double> row;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) row.push_back(std::stod(f));
    rows.push_back(std::move(row));
  }
  ASSERT_EQ(rows.size(), 2001u);
  auto column = [&](const std::string& n) {
    const auto it = std::find(names.begin(), names.end(), n);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  };
  for (const char* dof :
       {"body.heave", "body.pitch", "body.roll", "front_axle.heave", "rear_axle.roll"}) {
    const int q = column(dof), v = column(std::string(dof) + ".rate");
    ASSERT_GE(q, 0) << dof << " in " << header;
    ASSERT_GE(v, 0) << dof << ".rate";
    double worst = 0, scale = 0;
    for (std::size_t k = 500; k + 1 < rows.size(); ++k) {
      const double diff = (rows[k + 1][q] - rows[k - 1][q]) / 0.002;
      worst = std::max(worst, std::abs(diff - rows[k][v]));
      scale = std::max(scale, std::abs(rows[k][v]));
    }
    EXPECT_GT(scale, 0.0) << dof << " does not move";
    EXPECT_LT(worst, 0.02 * scale) << dof;
  }
  const auto a = run("analyze " + csv.string() + " --correlation --json");
  ASSERT_EQ(a.code, 0) << a.output;
  EXPECT_NE(a.output.find("\"body.heave\",\"body.pitch\""), std::string::npos) << a.output;
}

TEST(modes_cli, json_lists_ascending_frequencies) {
  const auto r = run("modes --preset county29 --json");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("\"modes\""), std::string::npos) << r.output;
  // Frequencies appear in ascending order.
  double previous = -1.0;
  int count = 0;
  for (std::size_t pos = 0; (pos = r.output.find("\"frequency_hz\":", pos)) != std::string::npos;) {
    pos += 15;
    const double f = std::stod(r.output.substr(pos));
    EXPECT_GE(f, previous);
    previous = f;
    ++count;
  }
  EXPECT_GE(count, 7);
  // The QCVN 09:2015/BGTVT check of the body modes (county29: all below 2.5 Hz).
  EXPECT_NE(r.output.find("\"qcvn_09_2015\":{\"rule\":\"sprung-mass natural frequency at full "
                          "load <= 2.5 Hz\",\"checks\":[{\"dof\":\"body.roll\""),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("\"verdict\":\"fail\""), std::string::npos) << r.output;
}

// The flexible preset through the binary: its free-body modes from the FE model in the plausible
// band, then the static correction's pseudo-modes, named as such.
TEST(modes_cli, flexible_preset_lists_its_elastic_modes_and_the_static_correction) {
  const auto r = run("modes --preset county29-flex");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("elastic modes of the free body"), std::string::npos) << r.output;
  const auto first = r.output.find("body.elastic1 ");
  ASSERT_NE(first, std::string::npos) << r.output;
  std::istringstream row(r.output.substr(first));
  std::string dof;
  int fe_mode = 0;
  double f = 0;
  row >> dof >> fe_mode >> f;
  EXPECT_GE(f, 5.0);
  EXPECT_LE(f, 20.0);
  EXPECT_NE(r.output.find("body.static33 "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the static correction of the modes not kept"), std::string::npos);
  const auto j = run("modes --preset county29-flex --json");
  ASSERT_EQ(j.code, 0) << j.output;
  EXPECT_NE(j.output.find("\"dof\":\"body.static1\",\"fe_mode\":0"), std::string::npos) << j.output;
  EXPECT_NE(j.output.find("\"static_correction\":true"), std::string::npos);
}

}  // namespace
