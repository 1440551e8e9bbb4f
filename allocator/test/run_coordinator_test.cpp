#include "mrtmp/allocator/run_coordinator.h"

#include <gtest/gtest.h>

namespace mrtmp::allocator {
namespace {

AgentInfo Ready(const std::string& id, std::uint64_t round = 0) {
  return {id, 1, true, "d1", round};
}

TEST(RunCoordinatorTest, AnnouncesOnceEveryRobotHasAReadyAgent) {
  RunCoordinator c({});
  c.OnAgent(Ready("r1"), 0.0);  // before the world: kept
  EXPECT_FALSE(c.Tick(0.1));
  EXPECT_EQ(c.phase(), RunPhase::kWaitingForWorld);
  c.OnScene({"r1", "r2"}, {"t1", "t2"}, "d1", 1.0);
  EXPECT_FALSE(c.Tick(1.1));
  c.OnAgent({"r2", 1, false, "", 0}, 1.2);  // alive, scene incomplete
  EXPECT_FALSE(c.Tick(1.3));
  EXPECT_EQ(c.LiveAgents().size(), 2u);
  EXPECT_EQ(c.ReadyAgents(), std::vector<std::string>{"r1"});
  c.OnAgent(Ready("r2"), 1.4);
  const auto a = c.Tick(1.5);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->round_id, 1u);
  EXPECT_EQ(a->targets, (std::vector<std::string>{"t1", "t2"}));
  EXPECT_EQ(a->robots, (std::vector<std::string>{"r1", "r2"}));
  EXPECT_EQ(c.phase(), RunPhase::kAnnounced);
  c.OnAgent(Ready("r1", 1), 1.6);
  EXPECT_FALSE(c.Tick(1.7));
  EXPECT_EQ(c.phase(), RunPhase::kAnnounced);
  c.OnAgent(Ready("r2", 1), 1.8);
  c.Tick(1.9);
  EXPECT_EQ(c.phase(), RunPhase::kFinished);
  EXPECT_TRUE(c.success());
  EXPECT_NE(c.summary().find("r1, r2"), std::string::npos);
}

TEST(RunCoordinatorTest, StartsWithTheReadyAgentsAfterTheWait) {
  RunCoordinator c({5.0, 5.0});
  c.OnScene({"r1", "r2"}, {"t1"}, "d1", 0.0);
  c.OnAgent(Ready("r1"), 0.5);
  EXPECT_FALSE(c.Tick(4.9));
  const auto a = c.Tick(5.0);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->robots, std::vector<std::string>{"r1"});
}

TEST(RunCoordinatorTest, FailsWhenNoAgentComes) {
  RunCoordinator c({2.0, 5.0});
  c.OnScene({"r1"}, {"t1"}, "d1", 0.0);
  c.OnAgent({"r1", 1, true, "other-digest", 0}, 0.5);  // a different scene: not ready
  EXPECT_FALSE(c.Tick(2.0));
  EXPECT_EQ(c.phase(), RunPhase::kFinished);
  EXPECT_FALSE(c.success());
  EXPECT_NE(c.summary().find("no agent"), std::string::npos);
}

TEST(RunCoordinatorTest, SilentOrLostAgentsFailTheRound) {
  RunCoordinator c({1.0, 3.0});
  c.OnScene({"r1", "r2"}, {"t1"}, "d1", 0.0);
  c.OnAgent(Ready("r1"), 0.1);
  c.OnAgent(Ready("r2"), 0.1);
  ASSERT_TRUE(c.Tick(0.2));
  c.OnAgent(Ready("r1", 1), 0.3);
  c.OnAgentLost("r2", 0.4);
  c.Tick(0.5);
  EXPECT_EQ(c.phase(), RunPhase::kFinished);
  EXPECT_FALSE(c.success());
  EXPECT_NE(c.summary().find("lost before acknowledging: r2"), std::string::npos);

  RunCoordinator d({1.0, 3.0});
  d.OnScene({"r1"}, {"t1"}, "d1", 0.0);
  d.OnAgent(Ready("r1"), 0.1);
  ASSERT_TRUE(d.Tick(0.2));
  EXPECT_FALSE(d.Tick(3.1));
  EXPECT_EQ(d.phase(), RunPhase::kAnnounced);
  d.Tick(3.2);
  EXPECT_EQ(d.phase(), RunPhase::kFinished);
  EXPECT_NE(d.summary().find("no acknowledgement within 3 s: r1"), std::string::npos);
}

TEST(RunCoordinatorTest, IgnoresAgentsOfRobotsNotInTheScene) {
  RunCoordinator c({});
  c.OnAgent(Ready("r9"), 0.0);
  c.OnScene({"r1"}, {"t1"}, "d1", 0.1);
  c.OnAgent(Ready("r7"), 0.2);
  EXPECT_TRUE(c.LiveAgents().empty());
  EXPECT_EQ(c.strangers(), (std::set<std::string>{"r7", "r9"}));
  c.OnAgent(Ready("r1"), 0.3);
  const auto a = c.Tick(0.4);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->robots, std::vector<std::string>{"r1"});
}

TEST(RunCoordinatorTest, RevisionMovesOnlyOnChange) {
  RunCoordinator c({});
  c.OnScene({"r1"}, {"t1"}, "d1", 0.0);
  c.OnAgent(Ready("r1"), 0.1);
  const auto rev = c.revision();
  c.OnAgent(Ready("r1"), 0.2);  // a heartbeat
  EXPECT_EQ(c.revision(), rev);
}

}  // namespace
}  // namespace mrtmp::allocator
