// Occupant models as data: hand-derived matrices of the shipped models, outputs, and the
// validation of bad model files (file, line and field named).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "busride/common/error.hpp"
#include "busride/occupant/lumped_model.hpp"
#include "busride/occupant/occupant_model.hpp"

namespace busride::occupant {
namespace {

const std::string source_model_path =
    std::string(BUSRIDE_CONFIG_DIR) + "/occupants/source-4dof.textproto";

TEST(SourceModel, MatricesEqualHandDerived) {
  const auto model = load_occupant_model(source_model_path);
  EXPECT_EQ(model->name(), "source-4dof");
  EXPECT_EQ(model->point_names(), (std::vector<std::string>{"seat", "pelvis", "chest", "head"}));
  const auto& sys = model->absolute_system();
  // DOFs: seat s, pelvis p, chest c, head h. Links: s–floor (7e3, 900), p–s (4e4, 2500),
  // c–p (3.5e4, 750), h–p (1.3e5, 250). Each link adds k to both diagonals and −k off-diagonal.
  Eigen::Matrix4d m = Eigen::Vector4d(15, 40, 15, 5).asDiagonal();
  Eigen::Matrix4d k;
  k << 7000 + 40000, -40000, 0, 0,                      //
      -40000, 40000 + 35000 + 130000, -35000, -130000,  //
      0, -35000, 35000, 0,                              //
      0, -130000, 0, 130000;
  Eigen::Matrix4d c;
  c << 900 + 2500, -2500, 0, 0,             //
      -2500, 2500 + 750 + 250, -750, -250,  //
      0, -750, 750, 0,                      //
      0, -250, 0, 250;
  EXPECT_EQ(Eigen::MatrixXd(sys.mass), Eigen::MatrixXd(m));
  EXPECT_EQ(Eigen::MatrixXd(sys.stiffness), Eigen::MatrixXd(k));
  EXPECT_EQ(Eigen::MatrixXd(sys.damping), Eigen::MatrixXd(c));
  // Floor inputs act through the seat mount only: G = [[k_gh, c_gh], 0, 0, 0].
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(4, 2);
  g(0, 0) = 7000;
  g(0, 1) = 900;
  EXPECT_EQ(sys.input, g);
  // Relative coordinates: same M, C, K, input −M·1.
  const auto& rel = model->relative_system();
  EXPECT_EQ(rel.stiffness, sys.stiffness);
  EXPECT_EQ(rel.damping, sys.damping);
  EXPECT_EQ(Eigen::MatrixXd(rel.input), Eigen::MatrixXd(Eigen::Vector4d(-15, -40, -15, -5)));
}

TEST(SourceModel, SeatForceReadOutIsTheMountSpringAndDamper) {
  const auto model = load_occupant_model("source-4dof");  // bare name: configs/occupants
  const auto& out = model->absolute_outputs();
  ASSERT_EQ(out.c.rows(), 5);
  EXPECT_EQ(out.names.back(), "seat_force");
  // F = k(q_seat − z) + c(q̇_seat − ż): on x = [q; q̇], u = [z, ż].
  Eigen::VectorXd x = Eigen::VectorXd::Zero(8);
  x(0) = 0.002;  // seat 2 mm above its rest position
  x(4) = -0.05;  // moving down
  const Eigen::Vector2d u(0.001, 0.01);
  const double f = (out.c.row(4) * x + out.d.row(4) * u)(0);
  EXPECT_NEAR(f, 7000 * (0.002 - 0.001) + 900 * (-0.05 - 0.01), 1e-12);
  const auto& rel = model->relative_outputs();
  Eigen::VectorXd xr = Eigen::VectorXd::Zero(8);
  xr(0) = 0.001;
  xr(4) = -0.06;
  EXPECT_NEAR((rel.c.row(4) * xr + rel.d.row(4) * Eigen::VectorXd::Constant(1, 3.0))(0), f, 1e-12);
}

TEST(RigidPassenger, MatricesAndAliases) {
  const auto model = load_occupant_model("rigid-passenger");
  EXPECT_EQ(model->point_names(), (std::vector<std::string>{"seat", "pelvis", "chest", "head"}));
  const auto& sys = model->absolute_system();
  ASSERT_EQ(sys.dofs(), 2);
  Eigen::Matrix2d k, c;
  k << 47000, -40000, -40000, 40000;
  c << 3400, -2500, -2500, 2500;
  EXPECT_EQ(Eigen::MatrixXd(sys.stiffness), Eigen::MatrixXd(k));
  EXPECT_EQ(Eigen::MatrixXd(sys.damping), Eigen::MatrixXd(c));
  EXPECT_EQ(sys.mass(1, 1), 60.0);
  // Chest and head read the pelvis row.
  const auto& out = model->absolute_outputs();
  EXPECT_EQ(out.c.row(1), out.c.row(2));
  EXPECT_EQ(out.c.row(1), out.c.row(3));
  EXPECT_EQ(point_index(*model, "head"), 3);
  EXPECT_THROW(point_index(*model, "knee"), std::out_of_range);
}

TEST(Loading, UnknownNameListsAvailableModels) {
  try {
    load_occupant_model("no-such-model");
    FAIL();
  } catch (const common::input_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no-such-model"), std::string::npos);
    EXPECT_NE(what.find("source-4dof"), std::string::npos) << what;
    EXPECT_NE(what.find("rigid-passenger"), std::string::npos) << what;
  }
  const auto names = available_occupant_models();
  EXPECT_NE(std::find(names.begin(), names.end(), "source-4dof"), names.end());
}

// Writes `text` to a temp file and expects loading to fail with `field` at `line`.
class BadModel : public ::testing::Test {
 protected:
  void expect_rejected(const std::string& text, const std::string& field, int line) {
    const auto dir =
        std::filesystem::temp_directory_path() / ("busride-occ-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto path =
        dir / (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
               ".textproto");
    std::ofstream(path) << text;
    try {
      load_occupant_model(path.string());
      FAIL() << "accepted a bad model: " << field;
    } catch (const common::input_error& e) {
      const std::string what = e.what();
      const std::string where = path.string() + ":" + std::to_string(line) + ":";
      EXPECT_EQ(what.rfind(where, 0), 0u) << what << "\nexpected to start with " << where;
      EXPECT_NE(what.find(field), std::string::npos) << what << "\nexpected field " << field;
    }
    std::filesystem::remove(path);
    std::error_code ec;
    std::filesystem::remove(dir, ec);  // only once empty: parallel tests share it
  }
  static constexpr const char* seat =
      "masses { name: \"seat\" mass_kg: 15 }\n"  // 1
      "links { mass: \"seat\" parent: \"floor\" stiffness_n_per_m: 7000 damping_n_s_per_m: 900 "
      "}\n";  // 2
};

TEST_F(BadModel, NonPositiveMass) {
  expect_rejected(std::string(seat) +
                      "masses {\n"            // 3
                      "  name: \"pelvis\"\n"  // 4
                      "  mass_kg: -40\n"      // 5
                      "}\n"
                      "links { mass: \"pelvis\" parent: \"seat\" stiffness_n_per_m: 4e4 }\n",
                  "masses[1].mass_kg", 5);
}

TEST_F(BadModel, MissingMassIsZero) {
  expect_rejected(std::string(seat) + "masses { name: \"pelvis\" }\n", "masses[1].mass_kg", 3);
}

TEST_F(BadModel, NonFiniteStiffness) {
  expect_rejected(std::string(seat) +
                      "masses { name: \"pelvis\" mass_kg: 40 }\n"  // 3
                      "links {\n"                                  // 4
                      "  mass: \"pelvis\"\n"                       // 5
                      "  parent: \"seat\"\n"                       // 6
                      "  stiffness_n_per_m: nan\n"                 // 7
                      "}\n",
                  "links[1].stiffness_n_per_m", 7);
}

TEST_F(BadModel, LinkToUnknownMass) {
  expect_rejected(std::string(seat) +
                      "masses { name: \"pelvis\" mass_kg: 40 }\n"                               // 3
                      "links { mass: \"pelvis\" parent: \"sweat\" stiffness_n_per_m: 4e4 }\n",  // 4
                  "links[1].parent", 4);
}

TEST_F(BadModel, UnconnectedMass) {
  expect_rejected(std::string(seat) +
                      "masses { name: \"pelvis\" mass_kg: 40 }\n"  // 3
                      "masses { name: \"head\" mass_kg: 5 }\n"     // 4
                      "links { mass: \"pelvis\" parent: \"seat\" stiffness_n_per_m: 4e4 }\n"
                      "links { mass: \"head\" parent: \"pelvis\" damping_n_s_per_m: 250 }\n",
                  "masses[2].name", 4);
}

TEST_F(BadModel, DuplicateName) {
  expect_rejected(std::string(seat) + "masses { name: \"seat\" mass_kg: 40 }\n",  // 3
                  "masses[1].name", 3);
}

TEST_F(BadModel, NoSeatPoint) {
  expect_rejected(
      "\n"
      "masses { name: \"pelvis\" mass_kg: 40 }\n"  // 2
      "links { mass: \"pelvis\" parent: \"floor\" stiffness_n_per_m: 4e4 }\n",
      "masses", 2);
}

TEST_F(BadModel, SyntaxErrorHasLine) {
  expect_rejected(std::string(seat) + "masses { name: \"pelvis\" mass_gk: 40 }\n", "mass_gk", 3);
}

}  // namespace
}  // namespace busride::occupant
