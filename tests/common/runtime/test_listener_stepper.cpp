// runtime::listener_stepper (issue 9): passes run on the threads that deliver data, one at a time,
// until done; what a pass throws, and a stall, end the owner's run() with that error. Real
// participants of both vendors on the shipped loopback profiles.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "busride/common/error.hpp"
#include "busride/runtime/listener_stepper.hpp"

namespace dds = busride::dds;
using busride::runtime::listener_stepper;
using namespace std::chrono_literals;

namespace {

int test_domain(int slot) {
  return dds::pick_domain_id(static_cast<std::uint64_t>(::getpid()) * 7 + slot);
}

const char* const topic = "busride_test_stepper";

// A reader on one participant, a writer on another (the same process), matched both ways.
struct link {
  std::unique_ptr<dds::participant> rp, wp;
  dds::reader<dds::wheel_input> in;
  dds::writer<dds::wheel_input> out;
  explicit link(dds::vendor v, int domain)
      : rp(dds::make_participant(v, domain, "stepper-reader")),
        wp(dds::make_participant(v, domain, "stepper-writer")),
        in(rp->create_reader<dds::wheel_input>(topic, dds::qos_kind::data)),
        out(wp->create_writer<dds::wheel_input>(topic, dds::qos_kind::data)) {
    EXPECT_TRUE(rp->wait_until([&] { return in.matched() >= 1; }, 10s));
    EXPECT_TRUE(wp->wait_until([&] { return out.matched() >= 1; }, 10s));
  }
  void write(std::int64_t k) {
    dds::wheel_input s;
    s.run = "stepper";
    s.k = k;
    s.steps = 1;
    out.write(s);
  }
};

class stepper : public ::testing::TestWithParam<dds::vendor> {};

TEST_P(stepper, TakesEverySampleOnceInOrderOnePassAtATime) {
  link l(GetParam(), test_domain(0));
  constexpr int n = 2000;
  std::vector<std::int64_t> got;
  std::vector<dds::wheel_input> batch;
  std::atomic<int> inside{0};
  int most_inside = 0;
  std::set<std::thread::id> threads;
  std::mutex threads_m;  // the set is also read after run(); passes never overlap anyway
  const auto owner = std::this_thread::get_id();
  listener_stepper s(
      *l.rp,
      [&](bool) {
        most_inside = std::max(most_inside, ++inside);
        {
          std::lock_guard lock(threads_m);
          threads.insert(std::this_thread::get_id());
        }
        batch.clear();
        l.in.take(batch);
        for (const auto& w : batch) got.push_back(w.k);
        --inside;
      },
      [&] { return got.size() >= static_cast<std::size_t>(n); });
  std::thread writer([&] {
    for (int k = 0; k < n; ++k) l.write(k);
  });
  s.run(50ms, 20s, [] { throw std::runtime_error("stalled"); });
  writer.join();
  ASSERT_EQ(got.size(), static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) ASSERT_EQ(got[k], k);
  EXPECT_EQ(most_inside, 1);
  std::lock_guard lock(threads_m);
  // The data hook ran passes on a thread other than the owner's (the writer's or a receive
  // thread: local delivery may happen on either).
  EXPECT_TRUE(std::any_of(threads.begin(), threads.end(), [&](auto id) { return id != owner; }));
}

TEST_P(stepper, WhatAPassThrowsEndsTheRunWithIt) {
  link l(GetParam(), test_domain(1));
  std::vector<dds::wheel_input> batch;
  listener_stepper s(
      *l.rp,
      [&](bool) {
        batch.clear();
        l.in.take(batch);
        for (const auto& w : batch)
          if (w.k == 7) throw busride::common::input_error("sample 7", "refused");
      },
      [] { return false; });
  for (int k = 0; k < 10; ++k) l.write(k);
  try {
    s.run(50ms, 20s, [] { throw std::runtime_error("stalled"); });
    FAIL() << "run() returned";
  } catch (const busride::common::input_error& e) {
    EXPECT_STREQ(e.what(), "sample 7: refused");
  }
}

TEST_P(stepper, NothingArrivingEndsTheRunAsStalled) {
  link l(GetParam(), test_domain(2));
  int owner_ticks = 0;
  listener_stepper s(
      *l.rp, [&](bool owner_tick) { owner_ticks += owner_tick ? 1 : 0; }, [] { return false; });
  EXPECT_THROW(s.run(10ms, 300ms, [] { throw std::runtime_error("stalled"); }), std::runtime_error);
  EXPECT_GE(owner_ticks, 1);  // the owner's own passes ran while it waited
}

// A real-time owner (issue 25): besides its ticks, its pass is due at next_ns(); with spin_ns it
// never runs that pass before the due time, however early the sleep ends.
TEST_P(stepper, APacedOwnerPassComesAtItsDueTimeNotBefore) {
  link l(GetParam(), test_domain(3));
  const auto now_ns = [] { return std::chrono::steady_clock::now().time_since_epoch().count(); };
  std::vector<std::int64_t> dues, seen;  // each due time set, and when the owner pass came
  listener_stepper s(
      *l.rp,
      [&](bool owner_tick) {
        if (!owner_tick) return;
        seen.push_back(now_ns());
        dues.push_back(now_ns() + 3'000'000);  // the next one 3 ms on
      },
      [&] { return seen.size() >= 5; });
  s.run(
      10s, 20s, [] { throw std::runtime_error("stalled"); },
      [&] { return dues.empty() ? -1 : dues.back(); }, 500'000);
  ASSERT_EQ(seen.size(), 5u);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i], dues[i - 1]) << i;
}

// A due time already past that the owner pass cannot serve (a real-time grant the chain holds
// back) makes the owner wait for data, not loop: it took a whole CPU at real-time priority for as
// long as a step was late. The owner passes while nothing arrives for 300 ms are its ticks
// (100 ms), not thousands; the pass a sample calls for then ends the wait.
TEST_P(stepper, AnOverdueOwnerPassWaitsForDataNotInALoop) {
  link l(GetParam(), test_domain(4));
  std::atomic<int> owner_passes{0};
  std::atomic<bool> got{false};
  dds::wheel_input sample;
  listener_stepper s(
      *l.rp,
      [&](bool owner_tick) {
        if (owner_tick) ++owner_passes;
        if (l.in.take_one(sample)) got = true;
      },
      [&] { return got.load(); });
  std::thread writer([&] {
    std::this_thread::sleep_for(300ms);
    l.write(1);
  });
  const auto past = std::chrono::steady_clock::now().time_since_epoch().count() - 1'000'000;
  s.run(
      100ms, 20s, [] { throw std::runtime_error("stalled"); }, [&] { return past; }, 0);
  writer.join();
  EXPECT_TRUE(got.load());
  EXPECT_LE(owner_passes.load(), 10) << "the owner looped while its due time was past";
}

INSTANTIATE_TEST_SUITE_P(vendors, stepper,
                         ::testing::Values(dds::vendor::fast, dds::vendor::cyclone),
                         [](const auto& i) { return std::string(dds::to_string(i.param)); });

TEST(StepThread, ReceiveByDefaultOwnOnRequestAnythingElseNamed) {
  ::unsetenv("BUSRIDE_STEP_THREAD");
  EXPECT_TRUE(busride::runtime::steps_on_receive_thread());
  ::setenv("BUSRIDE_STEP_THREAD", "receive", 1);
  EXPECT_TRUE(busride::runtime::steps_on_receive_thread());
  ::setenv("BUSRIDE_STEP_THREAD", "own", 1);
  EXPECT_FALSE(busride::runtime::steps_on_receive_thread());
  ::setenv("BUSRIDE_STEP_THREAD", "Own", 1);
  try {
    busride::runtime::steps_on_receive_thread();
    FAIL() << "accepted 'Own'";
  } catch (const busride::common::input_error& e) {
    EXPECT_EQ(e.where(), "BUSRIDE_STEP_THREAD");
    EXPECT_NE(std::string(e.what()).find("'Own'"), std::string::npos) << e.what();
  }
  ::unsetenv("BUSRIDE_STEP_THREAD");
}

}  // namespace
