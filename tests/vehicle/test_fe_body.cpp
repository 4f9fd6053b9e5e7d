// The CalculiX toolchain against closed form (a free-free beam, Euler–Bernoulli), the shipped
// modes file regenerated from its FE body, and ccx failures reported with the file at fault.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "busride/common/error.hpp"
#include "busride/vehicle/fe_body.hpp"
#include "busride/vehicle/vehicle_model.hpp"

namespace busride::vehicle::fem {
namespace {

namespace fs = std::filesystem;

// A 2 m steel bar, 60 mm (z) by 30 mm (y), in 20 B32R elements, free in space.
config::FeBody free_beam() {
  config::FeBody b;
  b.set_name("bar");
  auto* m = b.add_materials();
  m->set_name("steel");
  m->set_youngs_modulus_pa(2.1e11);
  m->set_poisson_ratio(0.3);
  m->set_density_kg_m3(7850);
  auto* s = b.add_sections();
  s->set_name("bar");
  s->set_material("steel");
  s->set_shape(config::FeSection::RECT);
  s->set_height_m(0.06);
  s->set_width_m(0.03);
  for (const auto& [name, x] : {std::pair{"end_a", 0.0}, {"mid", 1.0}, {"end_b", 2.0}}) {
    auto* n = b.add_nodes();
    n->set_name(name);
    n->set_x_m(x);
  }
  for (const auto& [name, from, to] :
       {std::tuple{"left", "end_a", "mid"}, std::tuple{"right", "mid", "end_b"}}) {
    auto* mem = b.add_members();
    mem->set_name(name);
    mem->set_section("bar");
    mem->set_from(from);
    mem->set_to(to);
    mem->set_elements(10);
    for (double v : {0.0, 0.0, 1.0}) mem->add_normal(v);
  }
  for (const char* n : {"end_a", "mid", "end_b"}) b.add_mount_nodes(n);
  b.set_elastic_modes(3);
  return b;
}

TEST(FreeFreeBeam, CalculixMatchesEulerBernoulliWithin1Percent) {
  const auto modes = compute_body_modes(free_beam());
  ASSERT_EQ(modes.modes_size(), 3);
  // Free-free beam: f = (βL)² / (2π L²) · √(EI / ρA), βL = 4.7300, 7.8532, 10.9956.
  const double e = 2.1e11, rho = 7850, len = 2.0, h = 0.06, w = 0.03, area = h * w;
  const double i_soft = h * w * w * w / 12, i_stiff = w * h * h * h / 12;
  auto f = [&](double beta_l, double i) {
    return beta_l * beta_l / (2 * M_PI * len * len) * std::sqrt(e * i / (rho * area));
  };
  // In order: first bending in the soft plane (y), first in the stiff plane (z), second soft.
  const double expected[] = {f(4.7300408, i_soft), f(4.7300408, i_stiff), f(7.8532046, i_soft)};
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(k);
    EXPECT_NEAR(modes.modes(k).frequency_hz() / expected[k], 1.0, 0.01);
  }
  // Modal mass of a free-free mode scaled to an end displacement of 1: m_total / 4 (the
  // Euler–Bernoulli shapes have ∫φ² dx = L when φ(0) = φ(L) = 2).
  const double mass = rho * area * len;
  EXPECT_NEAR(modes.mass_kg(), mass, 1e-9 * mass);
  EXPECT_NEAR(modes.modes(0).modal_mass_kg() / (mass / 4), 1.0, 0.01);
  // The first bending mode moves the ends in phase and the middle against them.
  double end_a = 0, mid = 0, end_b = 0;
  for (const auto& s : modes.modes(0).shape()) {
    const double u = std::hypot(s.uy_m(), s.uz_m()) * (s.uy_m() + s.uz_m() < 0 ? -1 : 1);
    (s.node() == "end_a" ? end_a : s.node() == "mid" ? mid : end_b) = u;
  }
  EXPECT_NEAR(std::abs(end_a), 1.0, 1e-6);
  EXPECT_NEAR(end_a, end_b, 1e-3);
  EXPECT_LT(mid * end_a, 0.0);
  // Mid-span amplitude of the first free-free mode against the end: 1.2156 / 2 (closed-form
  // shape cosh βx + cos βx − σ (sinh βx + sin βx), σ = 0.98250, at x = L/2).
  EXPECT_NEAR(std::abs(mid), 0.6078, 0.01);
}

TEST(FreeFreeBeam, ShippedModesFileIsWhatCalculixGivesForTheShippedBody) {
  const auto body = load_fe_body("county29-body");
  const auto shipped =
      load_body_modes(fs::path(config_dir()) / "vehicles" / "fe" / "county29-body.modes.textproto");
  const auto fresh = compute_body_modes(body, shipped.modes_size());
  ASSERT_EQ(fresh.modes_size(), shipped.modes_size());
  EXPECT_NEAR(fresh.mass_kg(), shipped.mass_kg(), 1e-6 * shipped.mass_kg());
  EXPECT_NEAR(fresh.pitch_inertia_kg_m2(), shipped.pitch_inertia_kg_m2(), 1e-3);
  EXPECT_NEAR(fresh.roll_inertia_kg_m2(), shipped.roll_inertia_kg_m2(), 1e-3);
  for (int k = 0; k < fresh.modes_size(); ++k) {
    SCOPED_TRACE(k);
    const auto& a = fresh.modes(k);
    const auto& b = shipped.modes(k);
    EXPECT_NEAR(a.frequency_hz(), b.frequency_hz(), 1e-5 * b.frequency_hz());
    EXPECT_NEAR(a.modal_mass_kg(), b.modal_mass_kg(), 1e-3 * b.modal_mass_kg());
    ASSERT_EQ(a.shape_size(), b.shape_size());
    // A mode's sign is arbitrary: compare up to one sign per mode.
    double dot = 0;
    for (int i = 0; i < a.shape_size(); ++i) dot += a.shape(i).uz_m() * b.shape(i).uz_m();
    const double sign = dot < 0 ? -1.0 : 1.0;
    for (int i = 0; i < a.shape_size(); ++i) {
      EXPECT_EQ(a.shape(i).node(), b.shape(i).node());
      EXPECT_NEAR(a.shape(i).uz_m(), sign * b.shape(i).uz_m(), 1e-4);
    }
  }
  // The static correction: compared as the flexibility its pseudo-modes carry, Σ ψψᵀ/ω² (the
  // pseudo-modes themselves are eigenvectors, with any sign, of nearly equal eigenvalues).
  EXPECT_EQ(fresh.residual_after_modes(), shipped.residual_after_modes());
  ASSERT_GT(shipped.residual_modes_size(), 0);
  auto flexibility = [](const busride::config::BodyModes& m) {
    const int n = m.mount_nodes_size();
    Eigen::MatrixXd r = Eigen::MatrixXd::Zero(n, n);
    for (const auto& p : m.residual_modes()) {
      const double w = 2 * M_PI * p.frequency_hz();
      Eigen::VectorXd psi(n);
      for (int i = 0; i < n; ++i) psi(i) = p.shape(i).uz_m();
      r += psi * psi.transpose() / (w * w * p.modal_mass_kg());
    }
    return r;
  };
  const Eigen::MatrixXd r_fresh = flexibility(fresh), r_shipped = flexibility(shipped);
  EXPECT_LE((r_fresh - r_shipped).cwiseAbs().maxCoeff(), 1e-5 * r_shipped.cwiseAbs().maxCoeff());
}

// The static correction is the free body's flexibility beyond the kept modes: a positive
// (semi-)definite matrix, here the drive-point residual of each suspension mount is a few 1e-8
// m/N (the suspension springs' 1e-5), and the pseudo-modes sit at the first mode not kept.
TEST(FreeFreeBeam, StaticCorrectionOfTheCoachBodyIsItsResidualFlexibility) {
  const auto shipped =
      load_body_modes(fs::path(config_dir()) / "vehicles" / "fe" / "county29-body.modes.textproto");
  ASSERT_EQ(shipped.residual_after_modes(), shipped.modes_size());
  const double last = shipped.modes(shipped.modes_size() - 1).frequency_hz();
  const int n = shipped.mount_nodes_size();
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(n, n);
  for (const auto& p : shipped.residual_modes()) {
    EXPECT_GT(p.frequency_hz(), last);
    const double w = 2 * M_PI * p.frequency_hz();
    Eigen::VectorXd psi(n);
    for (int i = 0; i < n; ++i) psi(i) = p.shape(i).uz_m();
    r += psi * psi.transpose() / (w * w * p.modal_mass_kg());
  }
  for (int i = 0; i < n; ++i) {
    if (shipped.mount_nodes(i).name().rfind("susp_", 0) != 0) continue;
    SCOPED_TRACE(shipped.mount_nodes(i).name());
    EXPECT_GT(r(i, i), 1e-9);
    EXPECT_LT(r(i, i), 1e-6);
  }
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r).eigenvalues().minCoeff(),
            -1e-9 * r.cwiseAbs().maxCoeff());
}

TEST(FreeFreeBeam, MassPropertiesOfTheCoachBodyAreTheCounty29Body) {
  const auto p = compute_mass_properties(load_fe_body("county29-body"));
  const auto rigid = vehicle_model::load("county29");
  EXPECT_NEAR(p.mass_kg, 5300.0, 0.5);
  EXPECT_NEAR(p.pitch_inertia_kg_m2, 58734.0, 5.0);
  EXPECT_NEAR(p.roll_inertia_kg_m2, 7876.0, 1.0);
  EXPECT_NEAR(p.cg_x_m, 0.0, 1e-3);
  EXPECT_NEAR(p.cg_y_m, 0.0, 1e-9);
  EXPECT_NEAR(p.cg_z_m, 0.0, 1e-3);
  EXPECT_DOUBLE_EQ(rigid.system().mass(0, 0), 5300.0);
}

TEST(Calculix, AFailingRunNamesTheDeckAndQuotesCcx) {
  try {
    run_ccx("*NODE\n1, 0, 0, 0\n*NOT A KEYWORD\n*STEP\n*STATIC\n*END STEP\n", "broken");
    FAIL() << "expected input_error";
  } catch (const common::input_error& e) {
    const std::string what = e.what();
    // ccx 2.20 crashes on this deck or reports *ERROR: either way the deck is named.
    EXPECT_NE(what.find("broken.inp"), std::string::npos) << what;
    EXPECT_NE(what.find("ccx"), std::string::npos) << what;
  }
}

TEST(Calculix, AMissingExecutableSaysWhatToInstall) {
  ::setenv("BUSRIDE_CCX", "/nonexistent/ccx", 1);
  try {
    run_ccx("*NODE\n1, 0, 0, 0\n", "job");
    ::unsetenv("BUSRIDE_CCX");
    FAIL() << "expected input_error";
  } catch (const common::input_error& e) {
    ::unsetenv("BUSRIDE_CCX");
    EXPECT_NE(std::string(e.what()).find("calculix-ccx"), std::string::npos) << e.what();
  }
}

TEST(Calculix, TemporaryFolderIsRemoved) {
  // A private TMPDIR, so that ccx runs of tests running beside this one are not counted.
  const fs::path tmp = fs::temp_directory_path() / ("busride-test-tmp-" + std::to_string(getpid()));
  fs::create_directories(tmp);
  const char* old = std::getenv("TMPDIR");
  const std::string saved = old ? old : "";
  ::setenv("TMPDIR", tmp.c_str(), 1);
  const auto modes = compute_body_modes(free_beam(), 1);
  if (old)
    ::setenv("TMPDIR", saved.c_str(), 1);
  else
    ::unsetenv("TMPDIR");
  EXPECT_EQ(modes.modes_size(), 1);
  EXPECT_TRUE(fs::is_empty(tmp));
  fs::remove_all(tmp);
}

TEST(Calculix, OutputWithoutAnEigenvalueTableIsNamed) {
  try {
    (void)parse_frequency_dat("nothing here\n", "x.dat");
    FAIL();
  } catch (const common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("x.dat"), std::string::npos);
  }
  try {
    (void)parse_steady_state_dat(
        " displacements (vx,vy,vz) for set S and time  0.1E+02\n 1 0 0 1\n", "y.dat");
    FAIL();
  } catch (const common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("imaginary"), std::string::npos) << e.what();
  }
}

TEST(Calculix, ModesFileWithAShapeAtAnUnknownNodeIsRefused) {
  const fs::path dir =
      fs::temp_directory_path() / ("busride-test-modes-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "m.textproto";
  {
    std::ofstream out(file);
    out << "mount_nodes { name: \"a\" }\nmodes { number: 7 frequency_hz: 9 modal_mass_kg: 100 "
           "shape { node: \"b\" uz_m: 1 } }\n";
  }
  EXPECT_THROW((void)load_body_modes(file), common::input_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace busride::vehicle::fem
