// Bad presets are rejected with the file, line and field named.
#include <gtest/gtest.h>

#include <regex>

#include "busride/common/error.hpp"
#include "vehicle_test_util.hpp"

namespace busride::vehicle {
namespace {

using testing::small_vehicle;

// Loads `text` from a file and returns the error message (empty if it loaded).
std::string load_error(const std::string& file_name, const std::string& text) {
  const std::string path = testing::write_temp(file_name, text);
  try {
    vehicle_model::load(path);
  } catch (const common::input_error& e) {
    return e.what();
  }
  return "";
}

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

// Line number (1-based) of the first line of `text` containing `needle`.
int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

TEST(VehicleValidation, TheSmallVehicleLoads) {
  EXPECT_EQ(load_error("ok.textproto", small_vehicle{}.text()), "");
}

TEST(VehicleValidation, ZeroMassIsRejectedWithFieldAndLine) {
  const std::string text = replace_once(small_vehicle{}.text(), "mass_kg: 80 ", "mass_kg: 0 ");
  const std::string msg = load_error("zero_mass.textproto", text);
  EXPECT_NE(msg.find("bodies[1] 'front_axle'.mass_kg"), std::string::npos) << msg;
  EXPECT_NE(msg.find("must be > 0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("zero_mass.textproto:" + std::to_string(line_of(text, "front_axle")) + ":"),
            std::string::npos)
      << msg;
}

TEST(VehicleValidation, NegativeMassIsRejected) {
  const std::string msg =
      load_error("negative_mass.textproto",
                 replace_once(small_vehicle{}.text(), "mass_kg: 1000 ", "mass_kg: -1000 "));
  EXPECT_NE(msg.find("bodies[0] 'body'.mass_kg"), std::string::npos) << msg;
}

TEST(VehicleValidation, NonFiniteValueIsRejected) {
  const std::string text =
      replace_once(small_vehicle{}.text(), "stiffness_n_per_m: 21000 ", "stiffness_n_per_m: inf ");
  const std::string msg = load_error("inf.textproto", text);
  EXPECT_NE(msg.find("elements[1] 'susp_fr'.stiffness_n_per_m: must be finite"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("inf.textproto:" + std::to_string(line_of(text, "inf ")) + ":"),
            std::string::npos)
      << msg;
  const std::string nan_msg =
      load_error("nan.textproto", replace_once(small_vehicle{}.text(), "x_m: 1.2 ", "x_m: nan "));
  EXPECT_NE(nan_msg.find("must be finite"), std::string::npos) << nan_msg;
}

TEST(VehicleValidation, ElementOnUnknownBodyIsRejected) {
  const std::string text = replace_once(small_vehicle{}.text(), "lower_point { body: \"rear_axle\"",
                                        "lower_point { body: \"rear_axel\"");
  const std::string msg = load_error("unknown_body.textproto", text);
  EXPECT_NE(msg.find("elements[2] 'susp_rl'.lower_point.body: unknown body 'rear_axel'"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find(":" + std::to_string(line_of(text, "rear_axel")) + ":"), std::string::npos)
      << msg;
}

TEST(VehicleValidation, UnknownRoadContactIsRejected) {
  const std::string msg = load_error(
      "unknown_contact.textproto",
      replace_once(small_vehicle{}.text(), "road_contact: \"rr\"", "road_contact: \"rear\""));
  EXPECT_NE(msg.find("elements[7] 'tyre_rr'.road_contact: unknown road contact 'rear'"),
            std::string::npos)
      << msg;
}

TEST(VehicleValidation, ZeroInertiaOfAPresentDofIsASingularMassMatrix) {
  const std::string text =
      replace_once(small_vehicle{}.text(), "roll_inertia_kg_m2: 40 ", "roll_inertia_kg_m2: 0 ");
  const std::string msg = load_error("singular_mass.textproto", text);
  EXPECT_NE(msg.find("bodies[1] 'front_axle'.roll_inertia_kg_m2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("mass matrix would be singular"), std::string::npos) << msg;
}

TEST(VehicleValidation, FreeBodyIsASingularStiffnessMatrix) {
  const std::string text =
      small_vehicle{}.text() + "bodies { name: \"loose\" mass_kg: 10 dofs: HEAVE x_m: 0.5 }\n";
  const std::string msg = load_error("free_body.textproto", text);
  EXPECT_NE(msg.find("stiffness matrix is singular: DOF 'loose.heave'"), std::string::npos) << msg;
}

TEST(VehicleValidation, AntiRollBarNeedsRollDofs) {
  const std::string text =
      replace_once(small_vehicle{}.text(), "body_b: \"rear_axle\"", "body_b: \"rear_axl\"");
  EXPECT_NE(load_error("arb.textproto", text).find("torsion_springs[1] 'arb_r'.body_b"),
            std::string::npos);
}

TEST(VehicleValidation, SyntaxErrorNamesLineAndColumn) {
  const std::string msg = load_error("syntax.textproto", "name: \"x\"\nbodies { mass_kg: }\n");
  EXPECT_NE(msg.find("syntax.textproto:2:"), std::string::npos) << msg;
}

TEST(VehicleValidation, UnknownPresetListsTheShippedOnes) {
  try {
    vehicle_model::load("no-such-coach");
    FAIL() << "loaded a missing preset";
  } catch (const common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("county29"), std::string::npos) << e.what();
  }
}

TEST(SeatValidation, SeatOutsideTheFloorIsRejectedWithItsLine) {
  const auto model = vehicle_model::load("county29");
  const std::string text =
      "name: \"bad\"\nseats { id: \"a\" x_m: 1.0 y_m: 0.2 }\nseats { id: \"roof\" x_m: 5.5 y_m: "
      "0.0 }\n";
  const std::string path = testing::write_temp("outside.textproto", text);
  try {
    load_seat_layout(path, model);
    FAIL() << "a seat off the floor was accepted";
  } catch (const common::input_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("outside.textproto:3:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("seat 'roof'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("outside the floor"), std::string::npos) << msg;
  }
  // The same mount given in code is rejected by the model too.
  EXPECT_THROW(model.with_seat_forces({{"roof", 5.5, 0.0, ""}}), common::input_error);
  EXPECT_THROW(model.floor_motion_outputs({{"wall", 0.0, 1.5, ""}}, model.system()),
               common::input_error);
}

TEST(SeatValidation, DuplicateIdsAndNonFiniteCoordinatesAreRejected) {
  const std::string dup = testing::write_temp(
      "dup.textproto", "seats { id: \"a\" x_m: 1 y_m: 0 }\nseats { id: \"a\" x_m: 0 y_m: 0 }\n");
  EXPECT_THROW(load_seat_layout(dup), common::input_error);
  const std::string nan =
      testing::write_temp("nan_seat.textproto", "seats { id: \"a\" x_m: nan y_m: 0 }\n");
  try {
    load_seat_layout(nan);
    FAIL();
  } catch (const common::input_error& e) {
    EXPECT_NE(std::string(e.what()).find("nan_seat.textproto:1:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace busride::vehicle
