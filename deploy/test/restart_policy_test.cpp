#include "mrtmp/deploy/restart_policy.h"

#include <gtest/gtest.h>

namespace mrtmp::deploy {
namespace {

using Verdict = RestartPolicy::Verdict;

// A killed world comes back after 1, 2, 4, 8 and 8 s; the sixth death is a fault.
TEST(RestartPolicyTest, AKilledRoleComesBackAfterGrowingPausesAtMostFiveTimes) {
  RestartPolicy p({"agents", "allocator", "world"});
  for (double expected : {1.0, 2.0, 4.0, 8.0, 8.0}) {
    const auto d = p.OnDeath("world", "world", true, 137);
    EXPECT_EQ(d.verdict, Verdict::kRestart);
    EXPECT_EQ(d.delay_s, expected);
  }
  EXPECT_EQ(p.restarts("world"), 5);
  EXPECT_EQ(p.OnDeath("world", "world", true, 137).verdict, Verdict::kFault);
  // Each process counts its own.
  EXPECT_EQ(p.OnDeath("allocator", "allocator", true, 137).delay_s, 1.0);
  EXPECT_EQ(p.restarts("allocator"), 1);
}

TEST(RestartPolicyTest, OnlyWhatThePolicyNamesAndOnlyWhenKilled) {
  RestartPolicy p({"world"});
  // An agent is not restarted here, but the run goes on without it, killed or not.
  EXPECT_EQ(p.OnDeath("agent r1", "agent", true, 137).verdict, Verdict::kGoOnWithout);
  EXPECT_EQ(p.OnDeath("agent r2", "agent", false, 1).verdict, Verdict::kGoOnWithout);
  // The allocator is not in the policy: its death is the caller's to judge.
  EXPECT_EQ(p.OnDeath("allocator", "allocator", true, 137).verdict, Verdict::kNotAFault);
  // A world that exits with a status of its own said why: not restarted.
  EXPECT_EQ(p.OnDeath("world", "world", false, 2).verdict, Verdict::kNotAFault);
  // A clean exit is no fault at all.
  EXPECT_EQ(p.OnDeath("agent r1", "agent", false, 0).verdict, Verdict::kNotAFault);
  EXPECT_EQ(p.restarts("world"), 0);
  RestartPolicy agents({"agents"});
  const auto d = agents.OnDeath("agent r1", "agent", true, 137);
  EXPECT_EQ(d.verdict, Verdict::kRestart);
  EXPECT_EQ(d.restart, 1);
}

}  // namespace
}  // namespace mrtmp::deploy
