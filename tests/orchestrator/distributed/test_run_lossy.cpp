// The chain on a lossy network (issue 14): `busride run` inside a network namespace of the test's
// own, whose loopback loses 5 % of the run's datagrams, delays the rest by 1 ms ± 0.5 ms (so
// they overtake each other) and duplicates 1 % (lossy_relay.hpp: nftables redirect + a relay
// thread; this kernel has no netem). One-way and two-way, Fast DDS, Cyclone DDS and mixed: the
// run's time series is bit-identical to the in-process chain's (`busride simulate`), and the
// relay's figures show that every impairment happened (datagrams dropped, duplicated, reordered).
//
// Needs root (ip netns) and nftables; without them each test is skipped, saying why.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "lossy_relay.hpp"
#include "netns_lab.hpp"
#include "skip_or_fail.hpp"
#include "test_run_helpers.hpp"

namespace busride::test {
namespace {

const int domain = 5;  // the namespace is private: no other run can be on it

const std::vector<std::string> scenario{
    "--seats", "front_passenger,row3", "--speed-kmh", "40", "--duration-s", "0.25", "--rate-hz",
    "1000"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::string cannot_run_here() {
  if (auto why = cannot_build_lab(); !why.empty()) return why;
  if (sh("command -v nft") != 0) return "no nft (Debian package nftables)";
  return "";
}

struct lossy_case {
  const char* name;
  std::vector<std::string> vendors;
  bool two_way;
};

class RunLossy : public ::testing::TestWithParam<lossy_case> {};

TEST_P(RunLossy, TimeSeriesIsBitIdenticalToInProcess) {
  BUSRIDE_SKIP_OR_FAIL_IF(cannot_run_here());
  const auto& c = GetParam();
  const auto dir = fresh_dir(std::string("lossy-") + c.name);
  const std::vector<std::string> coupling =
      c.two_way ? std::vector<std::string>{"--coupling", "two-way"} : std::vector<std::string>{};

  std::string log;
  ASSERT_EQ(run(with(with({"simulate"}, scenario),
                     with(coupling, {"--out", (dir / "simulate.csv").string()})),
                dir, log),
            0)
      << log;

  loopback_namespace ns(std::string("lossy-") + c.name);
  ASSERT_TRUE(ns.ok) << "cannot make network namespace " << ns.name;
  lossy_relay relay(ns.name, domain, impairment{});
  ASSERT_EQ(relay.error(), "");
  const auto rules = dir / "lossy.nft";
  std::ofstream(rules) << relay.nft_rules();
  ASSERT_EQ(sh(ns.exec() + "nft -f " + rules.string()), 0) << relay.nft_rules();

  const auto ch = start_command(
      with(
          {"ip", "netns", "exec", ns.name, busride_exe, "run"},
          with(with(scenario, coupling), with(c.vendors, {"--domain", std::to_string(domain),
                                                          "--timeseries", "--out", dir.string()}))),
      dir / "run.txt");
  const int rc = wait_for(ch, std::chrono::seconds(240));
  const auto f = relay.counts();
  std::printf(
      "[ %s ] datagrams %ld: dropped %ld (%.1f %%), duplicated %ld, reordered %ld; relay lag "
      "at most %ld us; longest announcement silence %ld ms sent, %ld ms delivered\n",
      c.name, f.received, f.dropped, 100.0 * f.dropped / std::max(1L, f.received), f.duplicated,
      f.reordered, f.max_late_us, f.max_spdp_gap_sent_ms, f.max_spdp_gap_delivered_ms);
  ASSERT_EQ(rc, 0) << slurp(dir / "run.txt");

  const auto ref = read_numeric_csv(dir / "simulate.csv");
  const auto got = read_numeric_csv(dir / "timeseries.csv");
  EXPECT_EQ(got.header, ref.header);
  ASSERT_EQ(got.rows.size(), ref.rows.size());
  EXPECT_GT(ref.rows.size(), 200u);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < ref.rows.size(); ++i) differing += got.rows[i] != ref.rows[i];
  EXPECT_EQ(differing, 0u) << "rows not bit-identical to the in-process chain";

  // The network was as bad as promised (thousands of datagrams: 5 % is 3-7 % here).
  EXPECT_GT(f.received, 2000);
  EXPECT_GT(f.dropped, f.received * 3 / 100);
  EXPECT_LT(f.dropped, f.received * 7 / 100);
  EXPECT_GT(f.duplicated, 0);
  EXPECT_GT(f.reordered, 0);
}

INSTANTIATE_TEST_SUITE_P(
    VendorsAndCouplings, RunLossy,
    ::testing::Values(
        lossy_case{"fast-one-way", {"--dds", "fast"}, false},
        lossy_case{"cyclone-one-way", {"--dds", "cyclone"}, false},
        lossy_case{"mixed-one-way", {"--dds", "fast", "--dds-vehicle", "cyclone"}, false},
        lossy_case{"fast-two-way", {"--dds", "fast"}, true},
        lossy_case{"cyclone-two-way", {"--dds", "cyclone"}, true},
        lossy_case{"mixed-two-way", {"--dds", "cyclone", "--dds-occupant", "fast"}, true}),
    [](const auto& info) {
      std::string n = info.param.name;
      for (auto& ch : n)
        if (ch == '-') ch = '_';
      return n;
    });

}  // namespace
}  // namespace busride::test
