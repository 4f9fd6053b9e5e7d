// --pin-cpus (issue 9): which CPU each kind of component gets, and that pinning takes.
#include <gtest/gtest.h>
#include <sched.h>

#include <thread>

#include "busride/common/cpu_affinity.hpp"
#include "busride/common/error.hpp"

namespace {
using namespace busride;

TEST(CpuPlacement, TheComputeChainSharesOneCpuAndEverythingElseTheOther) {
  const auto p = common::place_on({2, 5, 7});
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->control, 2);
  EXPECT_EQ(p->chain, 5);
  for (const char* kind : {"vehicle", "occupant", "sensor"}) EXPECT_EQ(p->of(kind), 5) << kind;
  for (const char* kind : {"orchestrator", "road", "evaluator", "sink"})
    EXPECT_EQ(p->of(kind), 2) << kind;
  EXPECT_FALSE(common::place_on({3}).has_value());  // one CPU: nothing to separate
  EXPECT_FALSE(common::place_on({}).has_value());
}

TEST(CpuPlacement, PinningBindsTheThreadAndThreadsItStartsLater) {
  const auto allowed = common::allowed_cpus();
  ASSERT_FALSE(allowed.empty());
  const int cpu = allowed.back();
  std::thread([&] {
    common::pin_to_cpu(cpu, "--cpu");
    EXPECT_EQ(common::allowed_cpus(), std::vector<int>{cpu});
    std::vector<int> child;
    std::thread([&] { child = common::allowed_cpus(); }).join();
    EXPECT_EQ(child, std::vector<int>{cpu});  // a DDS thread made afterwards stays there too
  }).join();
  EXPECT_EQ(common::allowed_cpus(), allowed);  // the test's own thread was not moved
}

TEST(CpuPlacement, ACpuThatIsNotThereIsNamed) {
  std::thread([] {
    try {
      common::pin_to_cpu(CPU_SETSIZE - 1, "--cpu");
      FAIL() << "pinned to a CPU this machine does not have";
    } catch (const common::input_error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("--cpu"), std::string::npos) << m;
      EXPECT_NE(m.find("CPU " + std::to_string(CPU_SETSIZE - 1)), std::string::npos) << m;
    }
    EXPECT_THROW(common::pin_to_cpu(-1, "--cpu"), common::input_error);
  }).join();
}

}  // namespace
