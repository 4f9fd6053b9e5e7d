#pragma once
// A test that needs what a machine may not allow (network namespaces, unshare, root, nftables,
// Slurm daemons) skips with the reason where the machine cannot provide it, but fails under
// CI=true: CI runs as root with scripts/setup.sh's packages, so there a missing capability is
// a broken machine, not a reason to pass.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace busride::test {

inline bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::strcmp(ci, "true") == 0;
}

}  // namespace busride::test

// In a test body: skips (or, under CI=true, fails) with `why` when `why` is not empty.
#define BUSRIDE_SKIP_OR_FAIL_IF(why)                                          \
  do {                                                                        \
    if (const std::string busride_why_ = (why); !busride_why_.empty()) {      \
      if (busride::test::in_ci())                                             \
        GTEST_FAIL() << busride_why_                                          \
                     << " (CI=true: CI must provide this; run as root after " \
                        "scripts/setup.sh)";                                  \
      GTEST_SKIP() << busride_why_;                                           \
    }                                                                         \
  } while (false)
