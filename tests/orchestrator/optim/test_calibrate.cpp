// busride calibrate (issue 28): a measurement simulated with known seat stiffness and damping,
// with 5 % noise, is fitted from ±40 % starts; the fit lands within 2 % and each 95 % interval
// covers the truth.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>

#include "busride/common/config_dir.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace {

// source-4dof with the seat mount's stiffness and damping replaced.
std::string occupant_with(double k, double c) {
  auto text =
      busride::test::read_file(busride::common::config_dir() / "occupants/source-4dof.textproto");
  text = std::regex_replace(text, std::regex("stiffness_n_per_m: 7000"),
                            "stiffness_n_per_m: " + std::to_string(k));
  text = std::regex_replace(text, std::regex("damping_n_s_per_m: 900 "),
                            "damping_n_s_per_m: " + std::to_string(c) + " ");
  return text;
}

// Adds Gaussian noise of 5 % of each column's r.m.s. to every column but time_s.
void add_noise(const fs::path& in, const fs::path& out) {
  std::ifstream f(in);
  std::string header;
  std::getline(f, header);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(f, line);) {
    std::vector<double> r;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) r.push_back(std::stod(cell));
    rows.push_back(r);
  }
  const std::size_t cols = rows.front().size();
  std::vector<double> rms(cols, 0);
  for (const auto& r : rows)
    for (std::size_t j = 1; j < cols; ++j) rms[j] += r[j] * r[j];
  std::mt19937 gen(2026);
  std::normal_distribution<double> normal;
  std::ofstream o(out);
  o << header << "\n";
  o.precision(17);
  for (const auto& r : rows) {
    o << r[0];
    for (std::size_t j = 1; j < cols; ++j)
      o << "," << r[j] + 0.05 * std::sqrt(rms[j] / static_cast<double>(rows.size())) * normal(gen);
    o << "\n";
  }
}

}  // namespace

TEST(calibrate_cli, recovers_seat_stiffness_and_damping_from_a_noisy_measurement) {
  busride::test::temp_dir tmp("calibrate");
  const double k_true = 8200, c_true = 1150;
  busride::test::write_file(tmp.path / "truth.textproto", occupant_with(k_true, c_true));
  const auto exe = busride::test::busride_exe().string();
  const std::vector<std::string> scenario{"--seats",     "row3", "--road",       "random",
                                          "--speed-kmh", "40",   "--duration-s", "4"};
  std::string output;
  auto sim = std::vector<std::string>{exe,          "simulate",
                                      "--occupant", (tmp.path / "truth.textproto").string(),
                                      "--out",      (tmp.path / "clean.csv").string()};
  sim.insert(sim.end(), scenario.begin(), scenario.end());
  ASSERT_EQ(busride::test::run_process(sim, output), 0) << output;
  add_noise(tmp.path / "clean.csv", tmp.path / "measured.csv");

  for (const auto& [fk, fc] : std::vector<std::pair<double, double>>{{1.4, 0.6}, {0.6, 1.4}}) {
    busride::test::write_file(tmp.path / "start.textproto",
                              occupant_with(fk * k_true, fc * c_true));
    auto cal = std::vector<std::string>{exe,
                                        "calibrate",
                                        (tmp.path / "measured.csv").string(),
                                        "--map",
                                        "row3.seat.acc_z=row3.seat.acc_z",
                                        "--map",
                                        "row3.head.acc_z=row3.head.acc_z",
                                        "--vary",
                                        "occupant.links[seat].stiffness_n_per_m=2000:20000",
                                        "--vary",
                                        "occupant.links[seat].damping_n_s_per_m=200:3000",
                                        "--occupant",
                                        (tmp.path / "start.textproto").string(),
                                        "--out",
                                        (tmp.path / "fit").string(),
                                        "--json"};
    cal.insert(cal.end(), scenario.begin(), scenario.end());
    ASSERT_EQ(busride::test::run_process(cal, output), 0) << output;
    const auto j = nlohmann::json::parse(output.substr(output.find('{')));
    ASSERT_EQ(j["parameters"].size(), 2u) << output;
    const double truth[2] = {k_true, c_true};
    const double start[2] = {fk * k_true, fc * c_true};
    for (std::size_t i = 0; i < 2; ++i) {
      const auto& p = j["parameters"][i];
      EXPECT_NEAR(p["start"].get<double>(), start[i], 1e-6 * start[i]);
      EXPECT_NEAR(p["value"].get<double>(), truth[i], 0.02 * truth[i]) << p;
      EXPECT_LE(p["ci_low"].get<double>(), truth[i]) << p;
      EXPECT_GE(p["ci_high"].get<double>(), truth[i]) << p;
      EXPECT_LT(p["ci_high"].get<double>() - p["ci_low"].get<double>(), 0.2 * truth[i]) << p;
    }
    EXPECT_LT(j["loss"].get<double>(), j["loss_start"].get<double>());
    EXPECT_GT(j["evaluations"].get<int>(), 2);
    ASSERT_EQ(j["pairs"].size(), 2u);
    EXPECT_GT(j["pairs"][0]["r2"].get<double>(), 0.99);
    for (const char* key : {"reference", "model", "offset_s", "rmse", "mae", "r", "r2"})
      EXPECT_TRUE(j["pairs"][0].contains(key)) << key;
    EXPECT_TRUE(fs::exists(tmp.path / "fit/best/occupant.textproto"));
  }
}

TEST(calibrate_cli, a_bad_path_or_column_exits_2) {
  busride::test::temp_dir tmp("calibrate-bad");
  const auto exe = busride::test::busride_exe().string();
  std::string output;
  ASSERT_EQ(busride::test::run_process({exe, "simulate", "--seats", "row3", "--duration-s", "1",
                                        "--out", (tmp.path / "m.csv").string()},
                                       output),
            0);
  const auto m = (tmp.path / "m.csv").string(), out = (tmp.path / "fit").string();
  EXPECT_EQ(
      busride::test::run_process({exe, "calibrate", m, "--map", "row3.seat.acc_z=row3.seat.acc_z",
                                  "--vary", "occupant.links[seat].damping_n_s=1:2", "--seats",
                                  "row3", "--duration-s", "1", "--out", out},
                                 output),
      2);
  EXPECT_NE(output.find("occupant.links[seat].damping_n_s_per_m"), std::string::npos) << output;
  EXPECT_EQ(busride::test::run_process({exe, "calibrate", m, "--map", "row3.nope=row3.seat.acc_z",
                                        "--vary", "occupant.links[seat].damping_n_s_per_m=1:2",
                                        "--seats", "row3", "--duration-s", "1", "--out", out},
                                       output),
            2);
  EXPECT_NE(output.find("no acceleration channel 'row3.nope'"), std::string::npos) << output;
}
