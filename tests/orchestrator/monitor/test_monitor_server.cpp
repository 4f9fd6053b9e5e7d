// The monitor's server alone (no run, no DDS): the endpoint text, a refused bind named, the state
// as JSON, and a client that stops reading: the producer is never held, the frames that client
// missed are counted, and another client still gets the newest frame.
#include <gtest/gtest.h>

#include <thread>

#include "busride/common/error.hpp"
#include "busride/monitor/monitor.hpp"
#include "monitor_test_util.hpp"

namespace mon = busride::monitor;
using namespace busride::test;

namespace {

TEST(MonitorEndpoint, AddressDefaultsToLoopback) {
  const auto e = mon::parse_endpoint("8080", "--monitor");
  EXPECT_EQ(e.address, "127.0.0.1");
  EXPECT_EQ(e.port, 8080);
  const auto any = mon::parse_endpoint("127.0.0.2:0", "--monitor");
  EXPECT_EQ(any.address, "127.0.0.2");
  EXPECT_EQ(any.port, 0);
  const auto v6 = mon::parse_endpoint("[::1]:9000", "--monitor");
  EXPECT_EQ(v6.address, "::1");
  EXPECT_EQ(v6.port, 9000);
}

TEST(MonitorEndpoint, MalformedTextIsNamed) {
  for (const char* bad : {"", "http", "70000", "-1", "localhost:80", "1.2.3:80", "[::1]9000"}) {
    try {
      mon::parse_endpoint(bad, "--monitor");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const busride::common::input_error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("--monitor ") + bad), std::string::npos)
          << e.what();
    }
  }
}

TEST(MonitorServer, PortInUseIsRefusedNamingIt) {
  mon::server first({"127.0.0.1", 0}, mon::run_page(), "--monitor");
  const int port = first.bound().port;
  ASSERT_GT(port, 0);
  try {
    mon::server second({"127.0.0.1", port}, mon::run_page(), "--monitor");
    FAIL() << "a second server bound port " << port;
  } catch (const busride::common::input_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("127.0.0.1:" + std::to_string(port)), std::string::npos) << what;
    EXPECT_NE(what.find("in use"), std::string::npos) << what;
  }
}

TEST(MonitorServer, AddressNotOnThisMachineIsRefusedNamingIt) {
  // 192.0.2.1 (TEST-NET-1) is on no interface here: the bind fails, nothing is sent.
  try {
    mon::server s({"192.0.2.1", 8080}, mon::run_page(), "--monitor");
    FAIL() << "bound 192.0.2.1";
  } catch (const busride::common::input_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("192.0.2.1:8080"), std::string::npos) << what;
    EXPECT_NE(what.find("not an address of this machine"), std::string::npos) << what;
  }
}

TEST(MonitorServer, ServesThePageChartJsAndTheState) {
  mon::server s({"127.0.0.1", 0}, mon::run_page(), "--monitor");
  s.start();
  mon::frame f;
  f.state = {{"status", "running"}, {"step", 7}};
  s.publish(f);
  const auto page = http_get("127.0.0.1", s.bound().port, "/");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("<script src=\"/chart.js\"></script>"), std::string::npos);
  const auto chart = http_get("127.0.0.1", s.bound().port, "/chart.js");
  EXPECT_EQ(chart.status, 200);
  EXPECT_NE(chart.body.find("Chart"), std::string::npos);
  const auto state =
      nlohmann::json::parse(http_get("127.0.0.1", s.bound().port, "/api/state").body);
  EXPECT_EQ(state.at("status"), "running");
  EXPECT_EQ(state.at("step"), 7);
  EXPECT_EQ(state.at("frames"), 1);
  EXPECT_EQ(state.at("dropped_frames"), 0);
}

// A stalled client: frames of ~40 kB at a high rate fill its 4 kB receive buffer and the
// socket's send buffer; the producer's offers all return (try_publish never waits: each one
// either takes the frame or leaves it), the frames published while that client was stuck are
// counted as dropped, and a client reading normally gets the last frame.
TEST(MonitorServer, StalledClientLosesFramesAndNeverHoldsTheProducer) {
  mon::server s({"127.0.0.1", 0}, mon::run_page(), "--monitor");
  s.set_series({"a", "b", "c"}, 1000.0);
  s.start();
  stalled_client stuck("127.0.0.1", s.bound().port);
  std::uint64_t taken = 0, left = 0;
  mon::frame f;
  for (int k = 0; k < 400; ++k) {
    for (int r = 0; r < 500; ++r) f.rows.push_back({k * 1.0 + r * 1e-3, 1.0 * r, 2.0 * r, 3.0 * r});
    f.state = {{"status", "running"}, {"step", k}};
    if (s.try_publish(f))
      ++taken;
    else
      ++left;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(taken + left, 400u);
  EXPECT_GT(taken, 0u);
  EXPECT_GT(s.dropped_frames(), 0u);
  const auto state =
      nlohmann::json::parse(http_get("127.0.0.1", s.bound().port, "/api/state").body);
  EXPECT_GT(state.at("dropped_frames").get<std::uint64_t>(), 0u);
  EXPECT_EQ(state.at("frames").get<std::uint64_t>(), taken);
  // The last offered state is the one shown, if it was taken; otherwise the one before.
  EXPECT_GE(state.at("step").get<int>(), 390);
}

}  // namespace
