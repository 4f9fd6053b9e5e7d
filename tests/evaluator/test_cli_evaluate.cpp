// `busride evaluate` end to end: runs the built binary on CSV files written here.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "busride/evaluator/acceleration_csv.hpp"
#include "busride/evaluator/metrics.hpp"
#include "busride/evaluator/shock.hpp"
#include "busride/evaluator/weighting.hpp"

namespace fs = std::filesystem;
namespace ev = busride::evaluator;

namespace {

const std::string binary = BUSRIDE_BINARY_DIR "/orchestrator/busride";

struct run_result {
  int code;
  std::string out, err;
};

// One folder per test process: ctest runs the tests of this file in parallel, and a shared
// stdout.txt let one test read another's output.
fs::path scratch() {
  static const fs::path dir = [] {
    const fs::path d = fs::path(BUSRIDE_BINARY_DIR) / "tests" / "evaluator_cli_scratch" /
                       std::to_string(::getpid());
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

struct scratch_cleanup : ::testing::Environment {
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratch(), ec);
  }
};
[[maybe_unused]] const auto* const cleanup =
    ::testing::AddGlobalTestEnvironment(new scratch_cleanup);

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string fmt_name(const std::string& stem, std::size_t i) {
  return stem + std::to_string(i) + ".csv";
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p) << text;
  return p;
}

// `busride SUBCOMMAND ARGS`, its standard output and error kept apart.
run_result run_busride(const std::string& subcommand, const std::string& args) {
  const fs::path out = scratch() / "stdout.txt", err = scratch() / "stderr.txt";
  const std::string cmd =
      binary + " " + subcommand + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

run_result run(const std::string& args) {
  return run_busride("evaluate", args);
}

// A steady record at fs: floor_x/y/z sines of 1 m/s^2 at 5 Hz (z), 1 Hz (x), 2 Hz (y).
std::string steady_record(double fs, double seconds) {
  std::ostringstream s;
  s << "time,floor_x,floor_y,floor_z\n";
  const int n = static_cast<int>(seconds * fs);
  for (int i = 0; i < n; ++i) {
    const double t = i / fs;
    s << t << "," << std::sin(2 * M_PI * 1 * t) << "," << std::sin(2 * M_PI * 2 * t) << ","
      << std::sin(2 * M_PI * 5 * t) << "\n";
  }
  return s.str();
}

double json_number(const std::string& json, const std::string& channel, const std::string& key) {
  const std::regex re("\"" + channel + "\":\\{[^}]*\"" + key + "\":([-0-9.eE+]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return std::nan("");
  return std::stod(m[1]);
}

}  // namespace

// The JSON carries every figure at full precision: the printed a_w reads back to exactly the
// double the evaluator computes from the same file.
TEST(CliEvaluate, JsonFiguresRoundTripExactly) {
  const auto file = write("round_trip.csv", steady_record(1000, 5));
  const auto r = run(file.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto table = ev::read_acceleration_csv(file.string());
  for (const auto& ch : table.channels) {
    ev::evaluation_options o;
    o.health_k = ch.axis == 'z' ? 1.0 : 1.4;
    const auto w = ch.axis == 'z' ? ev::weighting::wk : ev::weighting::wd;
    const auto m = ev::evaluate_channel(ch.samples, table.fs_hz, w, o);
    EXPECT_EQ(json_number(r.out, ch.name, "a_w"), m.a_w) << ch.name << ": " << r.out;
    EXPECT_EQ(json_number(r.out, ch.name, "vdv"), m.vdv) << ch.name;
  }
}

TEST(CliEvaluate, JsonHasMetricsAndDefaultWeightings) {
  const auto file = write("steady.csv", steady_record(1000, 30));
  const auto r = run(file.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  // a_w of a steady sine is |W(f)|/√2 (the start-up transient costs < 0.5 % over 30 s).
  const double z = json_number(r.out, "floor_z", "a_w");
  EXPECT_NEAR(z, std::abs(ev::analytic_response(ev::weighting::wk, 5)) / std::sqrt(2.0), 0.005 * z);
  const double x = json_number(r.out, "floor_x", "a_w");
  EXPECT_NEAR(x, std::abs(ev::analytic_response(ev::weighting::wd, 1)) / std::sqrt(2.0), 0.01 * x);
  EXPECT_NE(r.out.find("\"floor_z\":{\"column\":4,\"axis\":\"z\",\"weighting\":\"wk\""),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("\"floor_x\":{\"column\":2,\"axis\":\"x\",\"weighting\":\"wd\""),
            std::string::npos);
  EXPECT_NE(r.out.find("\"comfort_bands\":[\"a little uncomfortable\",\"fairly uncomfortable\"]"),
            std::string::npos)
      << r.out;  // a_w(z) = 0.735 lies in both overlapping bands
  EXPECT_NE(r.out.find("\"vector_sums\":{\"floor_*\""), std::string::npos) << r.out;
  EXPECT_FALSE(std::isnan(json_number(r.out, "floor_y", "vdv")));
  EXPECT_FALSE(std::isnan(json_number(r.out, "floor_y", "mtvv")));
  EXPECT_FALSE(std::isnan(json_number(r.out, "floor_y", "crest_factor")));
  // QCVN 27:2016/BYT beside ISO 2631-1: z a_w 0.735 is above 0.54, and the 5 Hz sine's r.m.s.
  // 0.707 in the 4 Hz octave is above its 0.57; x at 1 Hz: a_w 0.46 above 0.38.
  EXPECT_NE(r.out.find("\"qcvn27\":{\"a_w_limit\":0.54,\"weighted\":\"above\""), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("{\"centre_hz\":4,\"rms\":0.70"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"qcvn27\":{\"a_w_limit\":0.38,\"weighted\":\"above\""), std::string::npos);
  const auto table = run(file.string());
  EXPECT_NE(table.out.find("QCVN 27:2016/BYT floor_z"), std::string::npos) << table.out;
}

// `busride repeats`: three runs whose amplitudes are 1, 1.05 and 0.95 have a CV of 5 % (sample σ)
// on their r.m.s. and, the weighting being linear, on their a_w too.
TEST(CliRepeats, CvOfEachRunsFiguresAndABoxplot) {
  std::vector<std::string> files;
  for (const double amplitude : {1.0, 1.05, 0.95}) {
    std::ostringstream s;
    s << "time,floor_z,floor_x\n";
    for (int i = 0; i < 20000; ++i) {
      const double t = i / 1000.0;
      s << t << "," << 9.81 + amplitude * std::sin(2 * M_PI * 5 * t) << ","
        << 0.3 * std::sin(2 * M_PI * 1 * t) << "\n";
    }
    files.push_back(write(fmt_name("rep", files.size()), s.str()).string());
  }
  const auto plots = scratch() / "rep_plots";
  const auto r = run_busride(
      "repeats", files[0] + " " + files[1] + " " + files[2] + " --json --plot " + plots.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto cv = [&](const std::string& channel, const std::string& figure) {
    const std::regex re("\"channel\":\"" + channel + "\".*?\"" + figure +
                        "\":\\{[^}]*\"cv\":([-0-9.eE+]+)");
    std::smatch m;
    return std::regex_search(r.out, m, re) ? std::stod(m[1]) : std::nan("");
  };
  EXPECT_NEAR(cv("floor_z", "rms"), 0.05, 1e-4) << r.out;
  EXPECT_NEAR(cv("floor_z", "a_w"), 0.05, 1e-3) << r.out;
  EXPECT_NEAR(cv("floor_x", "a_w"), 0.0, 1e-9) << r.out;
  EXPECT_NE(r.out.find("\"verdict\":\"good\""), std::string::npos);
  EXPECT_GT(fs::file_size(plots / "repeats.png"), 1000u);
  // One run is no repeat; a channel that is zero in every run has no σ/μ.
  EXPECT_EQ(run_busride("repeats", files[0]).code, 2);
  std::ostringstream zero;
  zero << "time,floor_z\n";
  for (int i = 0; i < 2000; ++i) zero << i / 1000.0 << ",0\n";
  const auto z1 = write("zero1.csv", zero.str()), z2 = write("zero2.csv", zero.str());
  const auto bad = run_busride("repeats", z1.string() + " " + z2.string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("channel 'floor_z' a_w"), std::string::npos) << bad.err;
}

TEST(CliEvaluate, WeightingOverrideAndExposure) {
  const auto file = write("steady2.csv", steady_record(1000, 10));
  const auto r = run(file.string() + " --weighting floor_z=none --exposure-h 4 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"floor_z\":{\"column\":4,\"axis\":\"z\",\"weighting\":\"none\""),
            std::string::npos);
  EXPECT_NEAR(json_number(r.out, "floor_z", "a_w"), 1 / std::sqrt(2.0), 1e-4);
  // A(8) of the unweighted z (k = 1): 0.7071·sqrt(4/8) = 0.5.
  EXPECT_NEAR(json_number(r.out, "floor_z", "a8"), 0.5, 1e-4);
  EXPECT_NE(r.out.find("\"exposure\":{\"hours\":4"), std::string::npos);
}

// --shock: the JSON's `shock` object per seat-surface triple carries what the method gives for
// the same samples (ISO 2631-5:2004, shock.hpp); t_d from --exposure-h.
TEST(CliEvaluate, ShockGivesTheSpinalDosesOfEachSeatSurfaceTriple) {
  const auto file = write("shock.csv", steady_record(1000, 5));
  const auto r = run(file.string() + " --shock --exposure-h 2 --shock-exposure-years 10 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto table = ev::read_acceleration_csv(file.string());
  ev::shock_options o;
  o.daily_exposure_h = 2;
  o.exposure_years = 10;
  ev::shock_accumulator acc(table.fs_hz, o);
  for (std::size_t i = 0; i < table.samples; ++i)
    acc.add(table.find("floor_x")->samples[i], table.find("floor_y")->samples[i],
            table.find("floor_z")->samples[i]);
  const auto expected = ev::shock_values(acc.result());
  const auto& defs = ev::shock_metrics();
  for (std::size_t q = 0; q < defs.size(); ++q)
    EXPECT_EQ(json_number(r.out, "floor_\\*", defs[q].name), expected[q]) << defs[q].name << r.out;
  EXPECT_GT(expected[2], 0.5);  // D_z of a 1 m/s² sine is not nothing
  const auto text = run(file.string() + " --shock");
  EXPECT_NE(text.out.find("ISO 2631-5 floor_*"), std::string::npos) << text.out;
  std::string z_only = "time,acc_z\n";
  for (int i = 0; i < 1000; ++i) z_only += std::to_string(i / 1000.0) + ",1\n";
  const auto alone = run(write("z_only.csv", z_only).string() + " --shock");
  EXPECT_EQ(alone.code, 2);
  EXPECT_NE(alone.err.find("--shock: no seat-surface triple"), std::string::npos) << alone.err;
  const auto old = run(file.string() + " --shock --shock-age-years 90");
  EXPECT_EQ(old.code, 2);
  EXPECT_NE(old.err.find("ultimate strength"), std::string::npos) << old.err;
}

// --weighting CH=wb: BS 6841's Wb on a 5 Hz sine gives |Wb(5 Hz)|/√2.
TEST(CliEvaluate, Bs6841WbWeighting) {
  const auto file = write("wb.csv", steady_record(1000, 30));
  const auto r = run(file.string() + " --weighting floor_z=wb --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"floor_z\":{\"column\":4,\"axis\":\"z\",\"weighting\":\"wb\""),
            std::string::npos)
      << r.out;
  const double expected = std::abs(ev::analytic_response(ev::weighting::wb, 5)) / std::sqrt(2.0);
  EXPECT_NEAR(json_number(r.out, "floor_z", "a_w"), expected, 0.005 * expected);
}

TEST(CliEvaluate, TableOutputAndSkippedColumns) {
  std::ostringstream s;
  s << "time,row3.head.acc_z,row3.head.z,row3.floor.vel_z\n";
  for (int i = 0; i < 2000; ++i) s << i / 1000.0 << "," << std::sin(i * 0.03) << ",0,0\n";
  const auto r = run(write("sim.csv", s.str()).string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("row3.head.acc_z"), std::string::npos);
  EXPECT_NE(r.out.find("skipped column 3 'row3.head.z'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("skipped column 4 'row3.floor.vel_z'"), std::string::npos);
}

TEST(CliEvaluate, BadInputsExitTwoWithFileLineColumn) {
  struct bad_case {
    std::string name, text, args, expect;
  };
  std::string low_rate = "time,acc_z\n";
  for (int i = 0; i < 300; ++i) low_rate += std::to_string(i * 0.01) + ",1\n";
  const bad_case cases[] = {
      {"empty.csv", "", "", "empty.csv: the file is empty"},
      {"header_only.csv", "time,acc_z\n", "", "header_only.csv:2: no data rows"},
      {"backwards.csv", "time,acc_z\n0,1\n0.002,1\n0.001,1\n", "", "backwards.csv:4:1:"},
      {"uneven.csv", "time,acc_z\n0,1\n0.001,1\n0.0025,1\n0.003,1\n", "", "uneven.csv:4:1:"},
      {"nan.csv", "time,acc_x,acc_z\n0,1,1\n0.001,1,NaN\n", "", "nan.csv:3:3:"},
      {"text.csv", "time,acc_x,acc_z\n0,1,1\n0.001,x1,1\n", "", "text.csv:3:2:"},
      {"low_rate.csv", low_rate, "", "low_rate.csv:3:1: sample rate 100 Hz"},
      {"axis.csv", "time,sensor1\n0,1\n0.001,1\n", "", "axis.csv:1:2: cannot tell the axis"},
      {"unknown.csv", "time,acc_z\n0,1\n0.001,1\n", "--weighting seat_z=wk",
       "unknown.csv:1: --weighting seat_z=wk: no channel 'seat_z'"},
      {"skipped.csv", "time,acc_z,row.z\n0,1,1\n0.001,1,1\n", "--weighting row.z=wk",
       "skipped.csv:1:3: --weighting row.z=wk: column 'row.z' is not an acceleration"},
      {"badw.csv", "time,acc_z\n0,1\n0.001,1\n", "--weighting acc_z=wq", "unknown weighting 'wq'"},
  };
  for (const auto& c : cases) {
    const auto file = write(c.name, c.text);
    const auto r = run(file.string() + " " + c.args);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.name;
  }
  const auto missing = run((scratch() / "does_not_exist.csv").string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("does_not_exist.csv: cannot open"), std::string::npos);
}

// `busride compare`: a record against itself, and against a delayed, scaled copy (JSON contract).
TEST(CliCompare, SelfIsExactAndADelayedCopyIsFoundWithItsErrors) {
  auto record = [](double delay_s, double gain, double offset) {
    std::ostringstream s;
    s << "time,floor_z\n";
    for (int i = 0; i <= 10050; ++i) {
      const double t = i / 1000.0;
      s << t << "," << gain * std::sin(2 * M_PI * 2 * (t - delay_s)) + offset << "\n";
    }
    return s.str();
  };
  const auto ref = write("cmp_ref.csv", record(0, 1, 0));
  const auto model = write("cmp_model.csv", record(0.05, 0.8, 0.1));
  auto compare = [](const std::string& args) { return run_busride("compare", args); };
  auto field = [](const std::string& json, const std::string& key) {
    const auto at = json.find("\"" + key + "\":");
    return at == std::string::npos ? std::nan("") : std::atof(json.c_str() + at + key.size() + 3);
  };
  const auto self = compare(ref.string() + " " + ref.string() + " --align xcorr --json");
  ASSERT_EQ(self.code, 0) << self.err;
  EXPECT_NE(self.out.find("\"pairs\":[{\"reference\":\"floor_z\",\"model\":\"floor_z\""),
            std::string::npos)
      << self.out;
  EXPECT_EQ(field(self.out, "mae"), 0.0);
  EXPECT_EQ(field(self.out, "r"), 1.0);
  EXPECT_EQ(field(self.out, "offset_s"), 0.0);
  const auto r = compare(ref.string() + " " + model.string() + " --align xcorr --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(field(r.out, "offset_s"), 0.05, 1e-12) << r.out;
  EXPECT_NEAR(field(r.out, "mse"), 0.2 * 0.2 / 2 + 0.01, 1e-5) << r.out;
  EXPECT_NEAR(field(r.out, "r"), 1.0, 1e-5);
  EXPECT_NEAR(field(r.out, "r2"), 1 - (0.02 + 0.01) / 0.5, 1e-4);
  // --plot: the pair's time histories and PSDs as PNGs.
  const auto plots = scratch() / "cmp_plots";
  const auto plotted =
      compare(ref.string() + " " + model.string() + " --align xcorr --plot " + plots.string());
  ASSERT_EQ(plotted.code, 0) << plotted.err;
  for (const char* png : {"pair1.time.png", "pair1.psd.png"})
    EXPECT_GT(fs::file_size(plots / png), 1000u) << png;
  EXPECT_NE(plotted.out.find("floor_z"), std::string::npos) << plotted.out;
  // A pair that does not exist is named with both files' channels.
  const auto bad = compare(ref.string() + " " + model.string() + " --map floor_z=head_z");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("no acceleration channel 'head_z'"), std::string::npos) << bad.err;
}

// `busride analyze`: correlation and regression of constructed signals known in closed form.
TEST(CliAnalyze, CorrelationRegressionAndPsdPeaksOfConstructedSignals) {
  std::ostringstream s;
  s << "time,x1,x2,y\n";
  for (int i = 0; i < 10000; ++i) {
    const double t = i / 1000.0;
    const double x1 = std::sin(2 * M_PI * 3 * t), x2 = std::cos(2 * M_PI * 3 * t);
    s << t << "," << x1 << "," << x2 << "," << 2 + 0.5 * x1 - 1.5 * x2 << "\n";
  }
  const auto file = write("analyze.csv", s.str());
  const auto plots = scratch() / "analyze_plots";
  const std::string cmd = binary + " analyze " + file.string() +
                          " --psd --correlation --regress y=x1,x2 --json --plot " + plots.string() +
                          " >" + (scratch() / "an.txt").string() + " 2>" +
                          (scratch() / "an_err.txt").string();
  const int status = std::system(cmd.c_str());
  const std::string out = slurp(scratch() / "an.txt");
  ASSERT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 0) << slurp(scratch() / "an_err.txt");
  // r(x1, x2) = 0, r(y, x1) = 0.5 / √2.5, r(y, x2) = −1.5 / √2.5.
  const std::regex matrix(R"("correlation":\[\[([^\]]*)\],\[([^\]]*)\],\[([^\]]*)\]\])");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, matrix)) << out;
  auto values = [](const std::string& row) {
    std::vector<double> v;
    std::stringstream in(row);
    for (std::string f; std::getline(in, f, ',');) v.push_back(std::stod(f));
    return v;
  };
  const auto row3 = values(m[3]);
  ASSERT_EQ(row3.size(), 3u);
  EXPECT_NEAR(row3[0], 0.5 / std::sqrt(2.5), 1e-4);
  EXPECT_NEAR(row3[1], -1.5 / std::sqrt(2.5), 1e-4);
  EXPECT_NEAR(values(m[1])[1], 0.0, 1e-4);
  // Figures at full precision: the fit is exact to 6 digits (the CSV holds 6 of them).
  const auto figure = [&](const std::string& pattern) {
    std::smatch f;
    return std::regex_search(out, f, std::regex(pattern + "([-0-9.eE+]+)")) ? std::stod(f[1])
                                                                            : std::nan("");
  };
  EXPECT_NEAR(figure(R"(\{"name":"x1","coefficient":)"), 0.5, 5e-6) << out;
  EXPECT_NEAR(figure(R"(\{"name":"x2","coefficient":)"), -1.5, 5e-6) << out;
  EXPECT_NEAR(figure(R"("r2":)"), 1.0, 5e-7) << out;
  // The PSD's strongest peak lies at 3 Hz, to within one bin.
  std::smatch peak;
  ASSERT_TRUE(std::regex_search(
      out, peak,
      std::regex(R"("x1":\{"resolution_hz":([0-9.e-]+),"peaks":\[\{"f_hz":([0-9.e-]+))")))
      << out;
  EXPECT_NEAR(std::stod(peak[2]), 3.0, std::stod(peak[1])) << out;
  for (const char* f :
       {"channels.time.png", "channels.psd.png", "correlation.png", "correlation.csv"})
    EXPECT_GT(fs::file_size(plots / f), 50u) << f;
}

// `analyze --lowpass-hz --zero-phase --filtered-out`: a 5 Hz signal with 100 Hz noise comes out
// as the 5 Hz signal, in phase (the study's §4.7.3 processing).
TEST(CliAnalyze, ZeroPhaseLowPassRemovesTheNoiseAndKeepsTheSignal) {
  std::ostringstream s;
  s << "time,seat_z\n";
  for (int i = 0; i < 6000; ++i) {
    const double t = i / 1000.0;
    s << t << "," << std::sin(2 * M_PI * 5 * t) + 0.3 * std::sin(2 * M_PI * 100 * t) << "\n";
  }
  const auto file = write("noisy.csv", s.str());
  const auto filtered = scratch() / "filtered.csv";
  const std::string cmd =
      binary + " analyze " + file.string() + " --psd --lowpass-hz 20 --zero-phase --filtered-out " +
      filtered.string() + " >/dev/null 2>" + (scratch() / "lp_err.txt").string();
  const int status = std::system(cmd.c_str());
  ASSERT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 0) << slurp(scratch() / "lp_err.txt");
  std::ifstream in(filtered);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time_s,seat_z");
  int row = 0;
  double worst = 0;
  while (std::getline(in, line)) {
    const double t = std::stod(line.substr(0, line.find(',')));
    const double v = std::stod(line.substr(line.find(',') + 1));
    if (row >= 1000 && row < 5000)  // away from the ends
      worst = std::max(worst, std::abs(v - std::sin(2 * M_PI * 5 * t)));
    ++row;
  }
  EXPECT_EQ(row, 6000);
  // |H(5 Hz)|² = 1 / (1 + (5/20)^8) ≈ 1 − 1.5e-5; the 100 Hz part is down by ~1e-11.
  EXPECT_LT(worst, 1e-3);
}

// Issue 14: no NaN leaves a command unannounced. Against a constant reference r, R2 and MAPE are
// undefined: the table shows n/a with the reason under it, JSON has null with the reason in
// "notes", and standard error warns; "nan" is printed nowhere.
TEST(CliCompare, UndefinedFiguresAreNamedNotPrintedAsNan) {
  std::ostringstream flat, wave;
  flat << "time_s,seat_z\n";
  wave << "time_s,seat_z\n";
  for (int i = 0; i < 1000; ++i) {
    flat << i / 500.0 << ",0\n";
    wave << i / 500.0 << "," << std::sin(i / 50.0) << "\n";
  }
  const auto ref = write("undef_ref.csv", flat.str());
  const auto model = write("undef_model.csv", wave.str());
  auto compare = [](const std::string& args) { return run_busride("compare", args); };
  const auto table = compare(ref.string() + " " + model.string());
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_EQ(table.out.find("nan"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find(" n/a "), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("n/a: seat_z / seat_z: r and r2 are undefined"), std::string::npos)
      << table.out;
  EXPECT_NE(table.out.find("mape is undefined"), std::string::npos) << table.out;
  EXPECT_NE(table.err.find("r and r2 are undefined"), std::string::npos) << table.err;
  const auto json = compare(ref.string() + " " + model.string() + " --json");
  ASSERT_EQ(json.code, 0) << json.err;
  EXPECT_EQ(json.out.find("nan"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"r\":null"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"notes\":[\"mape is undefined"), std::string::npos) << json.out;
  // A defined comparison has no notes.
  const auto self = compare(model.string() + " " + model.string() + " --json");
  ASSERT_EQ(self.code, 0) << self.err;
  EXPECT_NE(self.out.find("\"notes\":[]"), std::string::npos) << self.out;
}

TEST(CliAnalyze, TheCorrelationOfAConstantChannelIsNamedNotPrintedAsNan) {
  std::ostringstream s;
  s << "time_s,seat_z,floor_z\n";
  for (int i = 0; i < 1000; ++i) s << i / 500.0 << "," << std::sin(i / 50.0) << ",0\n";
  const auto csv = write("analyze_constant.csv", s.str());
  for (const std::string flags : {"--correlation", "--correlation --json"}) {
    const auto r = run_busride("analyze", csv.string() + " " + flags);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("correlation of 'floor_z' is undefined: the channel is constant"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.err.find("floor_z"), std::string::npos) << r.err;
  }
}
