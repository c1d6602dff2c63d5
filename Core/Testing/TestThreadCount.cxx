// SPDX-License-Identifier: BSD-3-Clause
// The thread-count policy: explicit counts win, then this thread's override, then the
// process default, then the hardware.
#include "ThreadCount.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <thread>

using namespace treeremodel;

TEST(ThreadCount, ExplicitThenThreadOverrideThenProcessDefaultThenHardware)
{
  const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
  EXPECT_EQ(ResolveThreadCount(0), hardware);
  EXPECT_EQ(ResolveThreadCount(-3), hardware);
  EXPECT_EQ(ResolveThreadCount(7), 7u);

  SetDefaultThreadCount(5);
  EXPECT_EQ(DefaultThreadCount(), 5u);
  EXPECT_EQ(ResolveThreadCount(0), 5u);
  EXPECT_EQ(ResolveThreadCount(2), 2u);
  {
    const ScopedThreadCount one(1);
    EXPECT_EQ(ResolveThreadCount(0), 1u);
    EXPECT_EQ(ResolveThreadCount(3), 3u);
    unsigned seenElsewhere = 0;
    std::thread other([&] { seenElsewhere = ResolveThreadCount(0); });
    other.join();
    EXPECT_EQ(seenElsewhere, 5u); // the override is this thread's only
    {
      const ScopedThreadCount none(0); // no override: the outer one stays
      EXPECT_EQ(ResolveThreadCount(0), 1u);
      const ScopedThreadCount four(4);
      EXPECT_EQ(ResolveThreadCount(0), 4u);
    }
    EXPECT_EQ(ResolveThreadCount(0), 1u);
  }
  EXPECT_EQ(ResolveThreadCount(0), 5u);
  SetDefaultThreadCount(0);
  EXPECT_EQ(ResolveThreadCount(0), hardware);
}
