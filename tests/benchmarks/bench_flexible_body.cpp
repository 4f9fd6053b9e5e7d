// The study compared its lumped model with an Ansys FE model from 10 to 100 Hz (tables 3.6-3.8:
// % differences at 10 Hz steps, regressions with R²). This does that properly for the flexible
// county29: busride's floor-acceleration FRF at the two surveyed seats (modal superposition of
// 12 / 24 / 41 free-body modes, each with and without the static correction of the modes not
// kept) against the direct solution of the same FE body on the same suspension from CalculiX's
// own matrices (calculix_direct_floor_acceleration_frf), 1-100 Hz, road input at the front-left
// contact; once with the preset's 2 % body damping (viscous modal here, structural there) and
// once with the body undamped on both sides (the suspension dampers kept), which isolates the
// modal model from the damping model. Then the flexible against the rigid county29. The
// figures are printed; the timing benchmarks compare one busride FRF point with one direct
// CalculiX point. BUSRIDE_BENCH_KEEP=DIR keeps the decks and outputs.
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <google/protobuf/text_format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "busride/common/text_config.hpp"
#include "busride/vehicle/fe_frf.hpp"
#include "busride/vehicle/vehicle_model.hpp"

namespace {

using namespace busride::vehicle;
namespace fs = std::filesystem;

std::vector<seat_mount> surveyed(const vehicle_model& m) {
  std::vector<seat_mount> out;
  for (const auto& s : load_seat_layout("county29", m))
    if (s.id == "front_passenger" || s.id == "row3") out.push_back(s);
  return out;
}

busride::config::Vehicle flex_config() {
  busride::config::Vehicle cfg;
  busride::common::load_config(config_dir() + "/vehicles/county29-flex.textproto", cfg);
  cfg.mutable_flexible_body()->set_modes_file(config_dir() +
                                              "/vehicles/fe/county29-body.modes.textproto");
  return cfg;
}

void write_text(const google::protobuf::Message& m, const fs::path& file) {
  std::string text;
  if (!google::protobuf::TextFormat::PrintToString(m, &text)) throw std::runtime_error("print");
  std::ofstream out(file);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

double r_squared(const Eigen::VectorXd& model, const Eigen::VectorXd& reference) {
  const double mean = reference.mean();
  return 1.0 - (model - reference).squaredNorm() / (reference.array() - mean).square().sum();
}

void print_comparison() {
  const auto body = fem::load_fe_body("county29-body");
  const char* keep = std::getenv("BUSRIDE_BENCH_KEEP");
  const fs::path tmp =
      fs::temp_directory_path() / ("busride-bench-flex-" + std::to_string(getpid()));
  fs::create_directories(tmp);
  std::vector<double> f;
  for (double x = 1.0; x <= 30.0 + 1e-9; x += 0.5) f.push_back(x);
  const std::size_t n30 = f.size();
  for (double x = 35.0; x <= 100.0 + 1e-9; x += 5.0) f.push_back(x);
  // Modes files with 12 and 24 modes and their own static correction; 41 is the shipped one.
  std::map<int, fs::path> modes_file{
      {41, config_dir() + "/vehicles/fe/county29-body.modes.textproto"}};
  for (const int n : {12, 24}) {
    modes_file[n] = tmp / ("modes" + std::to_string(n) + ".textproto");
    fem::write_body_modes(fem::compute_body_modes(body, n), modes_file[n]);
  }
  // The preset's damping (viscous modal 2 % here, structural 2ζ in CalculiX), none, and the same
  // viscous β·K on both sides (ζ = 2 % at the first mode).
  const double beta = 2 * 0.02 / (2 * M_PI * 5.730458);
  for (const auto& [zeta, b] :
       std::vector<std::pair<double, double>>{{0.02, 0}, {0, 0}, {0, beta}}) {
    auto cfg = flex_config();
    cfg.mutable_flexible_body()->set_damping_ratio(zeta);
    cfg.mutable_flexible_body()->set_stiffness_proportional_damping_s(b);
    const fs::path preset = tmp / "county29-flex.textproto";
    write_text(cfg, preset);
    const auto t0 = std::chrono::steady_clock::now();
    const auto ccx = fem::calculix_direct_floor_acceleration_frf(
        body, preset.string(), "front_left", {"front_passenger", "row3"}, f,
        keep ? fs::path(keep) / fmt::format("zeta{:g}_beta{:g}", zeta, b) : fs::path{});
    const double ccx_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << fmt::format(
        "\n=== body damping: {} ===\n"
        "floor acceleration per m of road at front_left, |a| in m/s^2/m; CalculiX direct solution, "
        "{} frequencies in {:.1f} s\n",
        b > 0      ? fmt::format("viscous beta*K, beta = {:.4g} s, on both sides", b)
        : zeta > 0 ? fmt::format("{} % viscous modal in busride, structural {} in CalculiX",
                                 100 * zeta, 2 * zeta)
                   : std::string("none on either side (suspension dampers kept)"),
        f.size(), ccx_s);
    for (const int n : {12, 24, 41})
      for (const bool corrected : {true, false}) {
        auto c = cfg;
        c.mutable_flexible_body()->set_modes_file(modes_file[n].string());
        c.mutable_flexible_body()->set_mode_count(n);
        c.mutable_flexible_body()->set_without_static_correction(!corrected);
        const auto model = vehicle_model::from_config(c, preset.string());
        const auto seats = surveyed(model);
        const auto ours = fem::floor_acceleration_frf(model, seats, "front_left", f);
        std::cout << fmt::format(
            "\nbusride, {} free-body modes (to {:.1f} Hz){}\n", n,
            model.elastic_modes()[static_cast<std::size_t>(n - 1)].frequency_hz,
            corrected ? " + static correction" : ", no static correction");
        if (n == 41 && corrected) {
          std::cout << fmt::format("{:>6} {:>12} {:>12} {:>8} {:>12} {:>12} {:>8}\n", "f_hz",
                                   "fp_busride", "fp_ccx", "diff_%", "row3_busride", "row3_ccx",
                                   "diff_%");
          for (std::size_t k = 0; k < f.size(); ++k) {
            const double x = f[k];
            if (std::abs(x - 10 * std::round(x / 10)) > 1e-9 && x != 1.0 && x != 5.0) continue;
            const int r = static_cast<int>(k);
            std::cout << fmt::format(
                "{:>6.0f} {:>12.4g} {:>12.4g} {:>8.2f} {:>12.4g} {:>12.4g} {:>8.2f}\n", x,
                std::abs(ours(r, 0)), std::abs(ccx.acceleration(r, 0)),
                100 * (std::abs(ours(r, 0)) / std::abs(ccx.acceleration(r, 0)) - 1),
                std::abs(ours(r, 1)), std::abs(ccx.acceleration(r, 1)),
                100 * (std::abs(ours(r, 1)) / std::abs(ccx.acceleration(r, 1)) - 1));
          }
        }
        for (int s = 0; s < 2; ++s) {
          const int all = static_cast<int>(f.size()), low = static_cast<int>(n30);
          const Eigen::VectorXd a = ours.col(s).cwiseAbs(), b = ccx.acceleration.col(s).cwiseAbs();
          double worst30 = 0, worst = 0, at30 = 0;
          for (int k = 0; k < all; ++k) {
            const double d = std::abs(a(k) / b(k) - 1);
            if (k < low && d > worst30) {
              worst30 = d;
              at30 = f[static_cast<std::size_t>(k)];
            }
            worst = std::max(worst, d);
          }
          std::cout << fmt::format(
              "  {:<16} R^2 of |a| 1-30 Hz {:.5f}, 1-100 Hz {:.5f}; largest |diff| 1-30 Hz "
              "{:.2f} % (at {:.1f} Hz), 1-100 Hz {:.2f} %\n",
              seats[static_cast<std::size_t>(s)].id, r_squared(a.head(low), b.head(low)),
              r_squared(a, b), 100 * worst30, at30, 100 * worst);
        }
      }
  }
  fs::remove_all(tmp);
  const auto flex = vehicle_model::load("county29-flex");
  const auto seats = surveyed(flex);
  const auto rigid = vehicle_model::load("county29");
  const double f1 = flex.elastic_modes().front().frequency_hz;
  std::cout << fmt::format("\nflexible against rigid county29 (first elastic mode {:.2f} Hz)\n",
                           f1);
  std::vector<double> g;
  for (double x = 0.5; x <= 30.0; x += 0.5) g.push_back(x);
  std::vector<seat_mount> three = seats;
  for (const auto& s : load_seat_layout("county29", flex))
    if (s.id == "row8_3") three.push_back(s);
  for (const auto* contact : {"front_left", "rear_right"}) {
    const auto a = fem::floor_acceleration_frf(rigid, three, contact, g);
    const auto b = fem::floor_acceleration_frf(flex, three, contact, g);
    std::cout << fmt::format("input at {}: |flex| / |rigid| - 1 in %\n{:>6} {:>9} {:>9} {:>9}\n",
                             contact, "f_hz", "front_p", "row3", "row8_3");
    double within = 0;
    bool ok = true;
    for (int k = 0; k < a.rows(); ++k) {
      double worst = 0;
      for (int s = 0; s < 3; ++s)
        worst = std::max(worst, std::abs(std::abs(b(k, s)) / std::abs(a(k, s)) - 1));
      if (ok && worst <= 0.02) within = g[static_cast<std::size_t>(k)];
      if (worst > 0.02) ok = false;
      if (k % 4 == 1)
        std::cout << fmt::format("{:>6.1f} {:>9.2f} {:>9.2f} {:>9.2f}\n",
                                 g[static_cast<std::size_t>(k)],
                                 100 * (std::abs(b(k, 0)) / std::abs(a(k, 0)) - 1),
                                 100 * (std::abs(b(k, 1)) / std::abs(a(k, 1)) - 1),
                                 100 * (std::abs(b(k, 2)) / std::abs(a(k, 2)) - 1));
    }
    std::cout << fmt::format("all three seats within 2 % of rigid up to {:.1f} Hz ({:.2f} f1)\n",
                             within, within / f1);
  }
}

void BM_busride_frf_point(benchmark::State& state) {
  const auto flex = vehicle_model::load("county29-flex");
  const auto seats = surveyed(flex);
  for (auto _ : state)
    benchmark::DoNotOptimize(fem::floor_acceleration_frf(flex, seats, "front_left", {10.0}));
}
BENCHMARK(BM_busride_frf_point)->Unit(benchmark::kMicrosecond);

void BM_calculix_direct_frf_one_point(benchmark::State& state) {
  const auto body = fem::load_fe_body("county29-body");
  for (auto _ : state)
    benchmark::DoNotOptimize(fem::calculix_direct_floor_acceleration_frf(
        body, "county29-flex", "front_left", {"front_passenger", "row3"}, {10.0}));
}
BENCHMARK(BM_calculix_direct_frf_one_point)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  print_comparison();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
