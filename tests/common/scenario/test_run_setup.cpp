// The encoding in which a run's setup travels to the components (ScenarioAssignment) and the
// layout checks of a distributed run.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "busride/common/error.hpp"
#include "busride/scenario/run_setup.hpp"

namespace busride {
namespace {

// A setup whose every field differs from its default, as the orchestrator sends it.
common::distributed_setup every_field() {
  common::distributed_setup d;
  d.s.id = "sweep-7";
  d.s.vehicle = "/cfg/coach|v2.textproto";
  d.s.seat_layout = "county29";
  d.s.occupant = "model.fmu";
  d.s.speed_kmh = 0.1 + 0.2;  // 0.30000000000000004: needs all 17 digits
  d.s.seats = {"front_passenger", "row3"};
  d.s.duration_ns = 1'234'567'891;
  d.s.step_ns = 500'000;
  d.s.method = linear::integrator::cvode;
  d.s.coupling_mode = common::coupling::one_way;
  d.s.road.set_correlation(1.0 / 3.0);  // doubles inside the road message too
  d.s.road.mutable_sine()->set_amplitude_m(0.1 + 0.2);
  d.grant_window = 16;
  d.timeseries = true;
  d.sensor_csv["row3"] = "/tmp/floor.csv";
  d.sensor_column = "acc_z";
  d.sensors.push_back({"body",
                       "front_passenger",
                       "udp://127.0.0.1:9000?a=1|b=\"2\"\n",
                       "",
                       true,
                       {{"head", "h.z"}, {"chest", "c.z"}},
                       {{"head", 12.5}}});
  d.sensors.push_back({"road", "both", "file:/r.csv", "z", false, {}, {}});
  d.outputs.push_back({"floor", "row3", "file:/out.csv"});
  d.realtime.factor = 0.5;
  d.realtime.hard = true;
  d.realtime.tolerance_ns = 3;
  d.realtime.late = common::late_input::hold;
  d.realtime.input_timeout_ns = 7;
  d.realtime.max_garbled = 0;
  d.contacts = {{"front_left", 2.5, 1.0}, {"rear_right", -3.25, -1.0}};
  d.body_points = {"seat", "pelvis", "chest", "head"};
  d.coupled_mass_kg = 0.1 + 0.2;
  return d;
}

void expect_same(const common::distributed_setup& back, const common::distributed_setup& d) {
  EXPECT_EQ(back.s.id, d.s.id);
  EXPECT_EQ(back.s.vehicle, d.s.vehicle);
  EXPECT_EQ(back.s.seat_layout, d.s.seat_layout);
  EXPECT_EQ(back.s.occupant, d.s.occupant);
  EXPECT_EQ(back.s.road.SerializeAsString(), d.s.road.SerializeAsString());
  EXPECT_EQ(back.s.speed_kmh, d.s.speed_kmh);
  EXPECT_EQ(back.s.seats, d.s.seats);
  EXPECT_EQ(back.s.duration_ns, d.s.duration_ns);
  EXPECT_EQ(back.s.step_ns, d.s.step_ns);
  EXPECT_EQ(back.s.method, d.s.method);
  EXPECT_EQ(back.s.coupling_mode, d.s.coupling_mode);
  EXPECT_EQ(back.grant_window, d.grant_window);
  EXPECT_EQ(back.timeseries, d.timeseries);
  EXPECT_EQ(back.sensor_csv, d.sensor_csv);
  EXPECT_EQ(back.sensor_column, d.sensor_column);
  ASSERT_EQ(back.sensors.size(), d.sensors.size());
  for (std::size_t i = 0; i < d.sensors.size(); ++i) {
    const auto &a = back.sensors[i], &b = d.sensors[i];
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.target, b.target);
    EXPECT_EQ(a.source, b.source);
    EXPECT_EQ(a.column, b.column);
    EXPECT_EQ(a.beside_model, b.beside_model);
    EXPECT_EQ(a.channels, b.channels);
    EXPECT_EQ(a.tilt_deg, b.tilt_deg);
  }
  ASSERT_EQ(back.outputs.size(), d.outputs.size());
  for (std::size_t i = 0; i < d.outputs.size(); ++i) {
    EXPECT_EQ(back.outputs[i].topic, d.outputs[i].topic);
    EXPECT_EQ(back.outputs[i].seat, d.outputs[i].seat);
    EXPECT_EQ(back.outputs[i].sink, d.outputs[i].sink);
  }
  EXPECT_EQ(back.realtime.factor, d.realtime.factor);
  EXPECT_EQ(back.realtime.hard, d.realtime.hard);
  EXPECT_EQ(back.realtime.tolerance_ns, d.realtime.tolerance_ns);
  EXPECT_EQ(back.realtime.late, d.realtime.late);
  EXPECT_EQ(back.realtime.input_timeout_ns, d.realtime.input_timeout_ns);
  EXPECT_EQ(back.realtime.max_garbled, d.realtime.max_garbled);
  ASSERT_EQ(back.contacts.size(), d.contacts.size());
  for (std::size_t i = 0; i < d.contacts.size(); ++i) {
    EXPECT_EQ(back.contacts[i].name, d.contacts[i].name);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back.contacts[i].x_m),
              std::bit_cast<std::uint64_t>(d.contacts[i].x_m));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back.contacts[i].y_m),
              std::bit_cast<std::uint64_t>(d.contacts[i].y_m));
  }
  EXPECT_EQ(back.body_points, d.body_points);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(back.coupled_mass_kg),
            std::bit_cast<std::uint64_t>(d.coupled_mass_kg));
}

TEST(RunSetup, EncodingRoundTripsEveryFieldExactly) {
  const auto d = every_field();
  expect_same(common::decode_run_setup(common::encode_run_setup(d), "t"), d);
}

TEST(RunSetup, EncodingRoundTripsTheDefaults) {
  // Zeros are not printed in text format: the decoder must not fall back on the struct's
  // defaults (grant window 1, 5 s input timeout, max_garbled −1, ...).
  common::distributed_setup d;
  d.contacts = {{"c", 0.0, 0.0}};
  d.body_points = {"head"};
  expect_same(common::decode_run_setup(common::encode_run_setup(d), "t"), d);
  d.s.coupling_mode = common::coupling::two_way;
  d.realtime.max_garbled = 0;
  d.realtime.late = common::late_input::fail;
  expect_same(common::decode_run_setup(common::encode_run_setup(d), "t"), d);
}

TEST(RunSetup, DoublesSurviveBitForBit) {
  // Every double field goes through the same printer: the awkward values in the ones free of
  // range checks.
  for (const double v : {0.1 + 0.2, 1e-300, std::numeric_limits<double>::denorm_min(),
                         std::numeric_limits<double>::min() / 3, -0.0, 1.0 / 3.0, -1e300,
                         std::numeric_limits<double>::max(), std::nextafter(1.0, 2.0)}) {
    auto d = every_field();
    d.contacts[0].x_m = v;
    d.contacts[1].y_m = -v;
    d.coupled_mass_kg = v;
    d.s.road.set_correlation(v);
    d.sensors[0].tilt_deg["head"] = v < 80 && v > -80 ? v : 1.0;
    const auto text = common::encode_run_setup(d);
    SCOPED_TRACE(text);
    const auto back = common::decode_run_setup(text, "t");
    expect_same(back, d);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back.s.road.correlation()),
              std::bit_cast<std::uint64_t>(v));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back.sensors[0].tilt_deg.at("head")),
              std::bit_cast<std::uint64_t>(d.sensors[0].tilt_deg.at("head")));
  }
}

std::string decode_error(const std::string& text) {
  try {
    common::decode_run_setup(text, "assignment");
  } catch (const common::input_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(RunSetup, BadTextNamesLineColumnAndField) {
  const auto bad_value =
      decode_error("scenario {\n  id: \"x\"\n  speed_kmh: fast\n}\ncontacts { name: \"c\" }\n");
  EXPECT_NE(bad_value.find("assignment:3:14 field speed_kmh"), std::string::npos) << bad_value;
  const auto unknown = decode_error("grant_window: 2\nwindow: 3\n");
  EXPECT_NE(unknown.find("assignment:2:7 field window"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("no field named"), std::string::npos) << unknown;
  const auto no_facts = decode_error("grant_window: 2\n");
  EXPECT_NE(no_facts.find("assignment field contacts"), std::string::npos) << no_facts;
  // A well-formed setup the layout checks reject.
  auto d = every_field();
  d.grant_window = 0;
  const auto rejected = decode_error(common::encode_run_setup(d));
  EXPECT_NE(rejected.find("--grant-window"), std::string::npos) << rejected;

  common::distributed_setup two_way;
  two_way.s.coupling_mode = common::coupling::two_way;
  two_way.sensor_csv["row3"] = "x.csv";
  EXPECT_THROW(common::validate(two_way), common::input_error);  // sensor + two-way
}

TEST(RunSetup, ComponentsAndEndpointCountsFollowTheSensorsAndTheSeries) {
  common::distributed_setup d;
  EXPECT_EQ(common::components_of(d).size(), 4u);  // road, vehicle, occupant, evaluator
  EXPECT_EQ(common::expected_floor_writers(d), 1);
  // The occupant; the evaluator rates the floor relayed with the body responses.
  EXPECT_EQ(common::expected_floor_readers(d), 1);
  EXPECT_TRUE(common::floor_relayed(d));
  EXPECT_EQ(common::floor_rated_seats(d), d.s.seats);
  d.sensor_csv["row3"] = "floor.csv";
  d.timeseries = true;
  const auto comps = common::components_of(d);
  ASSERT_EQ(comps.size(), 5u);
  EXPECT_EQ(comps[3].id, "sensor-row3");
  EXPECT_EQ(comps[3].kind, "sensor");
  EXPECT_EQ(comps[3].seat, "row3");
  EXPECT_EQ(common::expected_floor_writers(d), 2);  // the vehicle and the sensor
  EXPECT_EQ(common::expected_floor_readers(d), 2);  // the occupant and the orchestrator's series
  EXPECT_EQ(common::expected_body_readers(d), 2);
  auto rated = d.s.seats;
  rated.erase(std::find(rated.begin(), rated.end(), "row3"));
  EXPECT_EQ(common::floor_rated_seats(d), rated);
  for (const auto& seat : d.s.seats) d.sensor_csv[seat] = seat + ".csv";
  EXPECT_TRUE(common::floor_rated_seats(d).empty());  // a sensor at every seat: z only
  d.sensor_csv.clear();
  d.sensors.push_back({"body", "row3", "file:/b.csv", "", false, {}, {}});
  EXPECT_EQ(common::floor_rated_seats(d), std::vector<std::string>{"front_passenger"});
}

TEST(RunSetup, ColocatedStagesAreOneProcessAndTakeTheirInputsDirectly) {
  EXPECT_EQ(common::colocation_group("evaluator,road,vehicle,occupant", "--colocate"),
            "road+vehicle+occupant+evaluator");  // chain order, whatever the order given
  for (const char* bad : {"road", "road,sensor", "road,road", "road,vehicle,wheel",
                          "vehicle,evaluator", "road,occupant"})
    EXPECT_THROW(common::colocation_group(bad, "--colocate"), common::input_error) << bad;

  common::distributed_setup d;
  d.s.coupling_mode = common::coupling::two_way;
  d.colocate = {"road+vehicle+occupant+evaluator"};
  const auto comps = common::components_of(d);
  ASSERT_EQ(comps.size(), 1u);
  EXPECT_EQ(comps[0].id, "road+vehicle+occupant+evaluator");
  EXPECT_EQ(common::process_of(d, "occupant"), "road+vehicle+occupant+evaluator");
  for (const auto& [consumer, topic] :
       std::vector<std::pair<std::string, std::string>>{{"vehicle", "wheel_input"},
                                                        {"occupant", "floor_motion"},
                                                        {"evaluator", "floor_motion"},
                                                        {"evaluator", "body_response"},
                                                        {"vehicle", "seat_force"}})
    EXPECT_TRUE(common::internal_input(d, consumer, topic)) << consumer << " " << topic;
  // Nobody reads a topic over DDS but the series and sinks.
  EXPECT_EQ(common::expected_wheel_readers(d), 0);
  EXPECT_EQ(common::expected_floor_readers(d), 0);
  EXPECT_EQ(common::expected_body_readers(d), 0);
  EXPECT_EQ(common::expected_force_readers(d), 0);
  EXPECT_NO_THROW(common::validate(d));
  const auto text = common::encode_run_setup(d);
  EXPECT_NE(text.find("colocate: \"road+vehicle+occupant+evaluator\""), std::string::npos) << text;

  // Road and vehicle in one process, the rest apart: the occupant reads the floor over DDS.
  common::distributed_setup upstream;
  upstream.colocate = {"road+vehicle"};
  upstream.timeseries = true;
  EXPECT_EQ(common::components_of(upstream).size(), 3u);
  EXPECT_TRUE(common::internal_input(upstream, "vehicle", "wheel_input"));
  EXPECT_FALSE(common::internal_input(upstream, "occupant", "floor_motion"));
  EXPECT_EQ(common::expected_wheel_readers(upstream), 0);
  EXPECT_EQ(common::expected_floor_readers(upstream), 2);  // occupant, series

  // A floor sensor at row3: the co-located occupant takes front_passenger's floor from the
  // vehicle beside it and row3's over DDS.
  common::distributed_setup sensed;
  sensed.colocate = {"vehicle+occupant"};
  sensed.sensors.push_back({"floor", "row3", "udp:127.0.0.1:9", "", false, {}, {}});
  EXPECT_FALSE(common::internal_input(sensed, "occupant", "floor_motion", "row3"));
  EXPECT_TRUE(common::internal_input(sensed, "occupant", "floor_motion", "front_passenger"));
  EXPECT_EQ(common::expected_floor_readers(sensed), 1);  // the occupant
  // The co-located vehicle's floor writer waits for nobody; the occupant's reader (row3 only)
  // waits only for the sensor.
  EXPECT_EQ(common::expected_floor_readers(sensed, "vehicle+occupant"), 0);
  EXPECT_EQ(common::expected_floor_writers(sensed, "vehicle+occupant"), 1);

  // The evaluator beside the occupant alone reads floor_motion itself; beside the vehicle it
  // takes the floor directly.
  common::distributed_setup sink_side;
  sink_side.colocate = {"occupant+evaluator"};
  EXPECT_FALSE(common::floor_relayed(sink_side));
  EXPECT_EQ(common::expected_floor_readers(sink_side), 2);  // the occupant and the evaluator
  EXPECT_EQ(common::expected_floor_readers(sink_side, "occupant+evaluator"), 0);
  EXPECT_FALSE(common::floor_relayed(d));

  // A stage the run does not have, a kind in two groups.
  common::distributed_setup no_road;
  no_road.sensors.push_back({"road", "both", "udp:127.0.0.1:9", "", false, {}, {}});
  no_road.colocate = {"road+vehicle"};
  EXPECT_THROW(common::validate(no_road), common::input_error);
  common::distributed_setup twice;
  twice.colocate = {"road+vehicle", "vehicle+occupant"};
  EXPECT_THROW(common::validate(twice), common::input_error);
}

}  // namespace
}  // namespace busride
