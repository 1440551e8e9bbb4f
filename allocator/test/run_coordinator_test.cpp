#include "mrtmp/allocator/run_coordinator.h"

#include <gtest/gtest.h>

namespace mrtmp::allocator {
namespace {

const std::set<std::string> kObjects = {"t1", "t2", "a", "b"};

AgentInfo Ready(const std::string& id, std::uint64_t round = 0) {
  return {id, 1, true, "d1", round};
}

// The scene with robots r1 and r2 and these targets, both agents ready at 0.1 s, and
// round 1 announced to them at 0.2 s.
void AnnounceToTwo(RunCoordinator& c, const std::vector<std::string>& targets) {
  c.OnScene({"r1", "r2"}, targets, kObjects, "d1", 0.0);
  c.OnAgent(Ready("r1"), 0.1);
  c.OnAgent(Ready("r2"), 0.1);
  ASSERT_TRUE(c.Tick(0.2));
}

TEST(RunCoordinatorTest, AnnouncesOnceEveryRobotHasAReadyAgent) {
  RunCoordinator c({});
  c.OnAgent(Ready("r1"), 0.0);  // before the world: kept
  EXPECT_FALSE(c.Tick(0.1));
  EXPECT_EQ(c.phase(), RunPhase::kWaitingForWorld);
  c.OnScene({"r1", "r2"}, {"t1", "t2"}, kObjects, "d1", 1.0);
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
  // Bids: r1 has t1 free and t2 behind a, r2 the other way round.
  EXPECT_TRUE(c.OnBid("r1", 1, "t1", {true, {}}));
  EXPECT_TRUE(c.OnBid("r1", 1, "t2", {true, {"a"}}));
  EXPECT_TRUE(c.OnBid("r2", 1, "t1", {true, {"b"}}));
  EXPECT_FALSE(c.Tick(1.7));
  EXPECT_EQ(c.phase(), RunPhase::kAnnounced) << "r2 has not bid for t2 yet";
  EXPECT_TRUE(c.OnBid("r2", 1, "t2", {true, {}}));
  c.Tick(1.8);
  ASSERT_EQ(c.phase(), RunPhase::kAllocated);
  const auto alloc = c.TakeAllocation();
  ASSERT_TRUE(alloc);
  EXPECT_FALSE(c.TakeAllocation()) << "handed out once";
  EXPECT_EQ(alloc->epoch, 1u);
  EXPECT_EQ(alloc->assignments.queues.at("r1"), std::vector<std::string>{"t1"});
  EXPECT_EQ(alloc->assignments.queues.at("r2"), std::vector<std::string>{"t2"});
  c.OnAck("r1", 1, 1);
  c.OnAck("r2", 7, 1);  // another epoch: not this one
  c.Tick(1.9);
  EXPECT_EQ(c.phase(), RunPhase::kAllocated);
  c.OnAck("r2", 1, 1);
  c.Tick(2.0);
  EXPECT_EQ(c.phase(), RunPhase::kAllocated) << "accepted: now the robots pick";
  using P = RunCoordinator::Progress;
  EXPECT_NE(c.OnProgress("r2", "t1", P::kPicked, "", {}, 1, 2.1).error().find("allocated to 'r1'"),
            std::string::npos)
      << "only the robot a target is allocated to reports it";
  EXPECT_TRUE(c.OnProgress("r1", "t1", P::kPicked, "", {}, 1, 2.1));
  c.Tick(2.2);
  EXPECT_EQ(c.phase(), RunPhase::kAllocated) << "t2 is not picked yet";
  EXPECT_TRUE(c.OnProgress("r2", "t2", P::kPicked, "", {"a"}, 2, 2.3));
  c.Tick(2.4);
  EXPECT_EQ(c.phase(), RunPhase::kFinished);
  EXPECT_TRUE(c.success()) << c.summary();
  EXPECT_NE(c.summary().find("picked 2 of 2 targets: t1 by r1 (0 re-arranged), t2 by r2 (1 "
                             "re-arranged)"),
            std::string::npos)
      << c.summary();
}

// A robot that reports its target impossible: a new round gives it to another robot, never
// back to the one that failed; when every robot has failed it, the run ends failed.
TEST(RunCoordinatorTest, AFailedTargetGoesToANewRoundAmongTheOthers) {
  using P = RunCoordinator::Progress;
  RunCoordinator c({1.0, 3.0, 4.0, {}});
  c.OnScene({"r1", "r2"}, {"t1", "t2"}, kObjects, "d1", 0.0);
  for (const char* r : {"r1", "r2"}) c.OnAgent(Ready(r), 0.1);
  ASSERT_TRUE(c.Tick(0.2));
  // r1 is better at both.
  for (const char* t : {"t1", "t2"}) {
    c.OnBid("r1", 1, t, {true, {}});
    c.OnBid("r2", 1, t, {true, {"a", "b"}});
  }
  c.Tick(0.3);
  auto alloc = c.TakeAllocation();
  ASSERT_TRUE(alloc);
  EXPECT_EQ(alloc->assignments.queues.at("r1"), (std::vector<std::string>{"t1", "t2"}));
  c.OnAck("r1", 1, 1);
  c.OnAck("r2", 1, 1);
  c.Tick(0.4);
  EXPECT_TRUE(c.OnProgress("r1", "t1", P::kPicked, "", {}, 1, 0.5));
  EXPECT_TRUE(c.OnProgress("r1", "t2", P::kFailed, "out of reach", {}, 3, 0.6));
  const auto round2 = c.Tick(0.7);
  ASSERT_TRUE(round2) << "a new round for the failed target";
  EXPECT_EQ(round2->round_id, 2u);
  EXPECT_EQ(round2->targets, std::vector<std::string>{"t2"});
  c.OnBid("r1", 2, "t2", {true, {}});  // still the better bid, but r1 has failed it
  c.OnBid("r2", 2, "t2", {true, {"a", "b"}});
  c.Tick(0.8);
  alloc = c.TakeAllocation();
  ASSERT_TRUE(alloc) << RunPhaseName(c.phase()) << " " << c.summary();
  EXPECT_EQ(alloc->epoch, 2u);
  // The allocation holds every target: t1 stays with r1, t2 goes to r2.
  ASSERT_EQ(alloc->assignments.assignments.size(), 2u);
  EXPECT_EQ(alloc->assignments.queues.at("r2"), std::vector<std::string>{"t2"});
  EXPECT_EQ(alloc->assignments.queues.at("r1"), std::vector<std::string>{"t1"});
  c.OnAck("r1", 2, 1);
  c.OnAck("r2", 2, 1);
  c.Tick(0.9);
  EXPECT_TRUE(c.OnProgress("r2", "t2", P::kFailed, "blocked for good", {}, 5, 1.0));
  c.Tick(1.1);
  EXPECT_EQ(c.phase(), RunPhase::kFinished);
  EXPECT_FALSE(c.success());
  EXPECT_NE(c.summary().find("picked 1 of 2 targets"), std::string::npos) << c.summary();
  EXPECT_NE(c.summary().find("t2: every robot that tried failed (r1, r2): blocked for good"),
            std::string::npos)
      << c.summary();
}

// A failure holds for the table it was found on: r1 finds t2 blocked, r2 re-arranges a
// and b for it and fails too, and r1 gets t2 back; when r1 fails again with nothing
// re-arranged since, no robot is left and the run ends.
TEST(RunCoordinatorTest, ARobotThatFailedTriesAgainOnceOthersClearedTheTable) {
  using P = RunCoordinator::Progress;
  RunCoordinator c({1.0, 3.0, 4.0, {}});
  AnnounceToTwo(c, {"t2"});
  c.OnBid("r1", 1, "t2", {true, {}});
  c.OnBid("r2", 1, "t2", {true, {"a", "b"}});
  c.Tick(0.3);
  ASSERT_TRUE(c.TakeAllocation());
  c.OnAck("r1", 1, 1);
  c.OnAck("r2", 1, 1);
  c.Tick(0.4);
  EXPECT_TRUE(c.OnProgress("r1", "t2", P::kFailed, "blocked", {}, 2, 0.5));
  ASSERT_TRUE(c.Tick(0.6));
  c.OnBid("r1", 2, "t2", {true, {}});
  c.OnBid("r2", 2, "t2", {true, {"a", "b"}});
  c.Tick(0.7);
  auto alloc = c.TakeAllocation();
  ASSERT_TRUE(alloc);
  EXPECT_EQ(alloc->assignments.queues.at("r2"), std::vector<std::string>{"t2"});
  c.OnAck("r1", 2, 1);
  c.OnAck("r2", 2, 1);
  c.Tick(0.8);
  EXPECT_TRUE(c.OnProgress("r2", "t2", P::kActive, "", {"a"}, 2, 0.9));
  EXPECT_TRUE(c.OnProgress("r2", "t2", P::kFailed, "slots full", {"a", "b"}, 3, 1.0));
  EXPECT_EQ(c.targets().at("t2").failed_after.at("r1"), 0u);
  EXPECT_EQ(c.targets().at("t2").failed_after.at("r2"), 2u);
  const auto round3 = c.Tick(1.1);
  ASSERT_TRUE(round3) << "r1 failed before a and b were re-arranged: " << c.summary();
  c.OnBid("r1", 3, "t2", {true, {}});
  c.OnBid("r2", 3, "t2", {true, {}});  // r2's failure is as new as the table
  c.Tick(1.2);
  alloc = c.TakeAllocation();
  ASSERT_TRUE(alloc);
  EXPECT_EQ(alloc->assignments.queues.at("r1"), std::vector<std::string>{"t2"});
  c.OnAck("r1", 3, 1);
  c.OnAck("r2", 3, 1);
  c.Tick(1.3);
  // A restarted allocator knows what was re-arranged and who failed after what.
  RunCoordinator restored({1.0, 3.0, 4.0, {}});
  restored.Restore(c.DurableState(), 1.3);
  EXPECT_EQ(restored.targets().at("t2").failed_after, c.targets().at("t2").failed_after);
  EXPECT_TRUE(c.OnProgress("r1", "t2", P::kFailed, "still blocked", {}, 4, 1.4));
  c.Tick(1.5);
  EXPECT_EQ(c.phase(), RunPhase::kFinished);
  EXPECT_FALSE(c.success());
  EXPECT_NE(c.summary().find("every robot that tried failed (r1, r2): still blocked"),
            std::string::npos)
      << c.summary();
}

// Targets that arrive during the run: refused when they are no object, already a target,
// or too early or late; otherwise they wait for the allocation in force to be accepted and
// then get a round of their own, while the earlier assignments stand.
TEST(RunCoordinatorTest, TargetsArrivingAtRunTimeGetANewRound) {
  using P = RunCoordinator::Progress;
  using Refusals = std::vector<std::pair<std::string, std::string>>;
  RunCoordinator early({});
  EXPECT_EQ(early.AddTargets({"t2"}, 0.0),
            (Refusals{{"t2", "the world's scene is not known yet"}}));

  RunCoordinator c({1.0, 3.0, 4.0, {}});
  AnnounceToTwo(c, {"t1"});
  EXPECT_EQ(c.AddTargets({"t2"}, 0.25), Refusals{});
  EXPECT_EQ(c.round_targets(), std::vector<std::string>{"t1"}) << "round 1 is not changed";
  EXPECT_EQ(c.AddTargets({"zz", "t1", "t2"}, 0.26),
            (Refusals{{"zz", "no object of the scene has this id"},
                      {"t1", "already a target (pending)"},
                      {"t2", "already a target (pending)"}}));
  c.OnBid("r1", 1, "t1", {true, {}});
  c.OnBid("r2", 1, "t1", {true, {"a"}});
  c.Tick(0.3);
  auto alloc = c.TakeAllocation();
  ASSERT_TRUE(alloc);
  EXPECT_EQ(alloc->assignments.assignments.size(), 1u);
  EXPECT_FALSE(c.Tick(0.35)) << "no new round before the allocation is accepted";
  c.OnAck("r1", 1, 1);
  c.OnAck("r2", 1, 1);
  c.Tick(0.4);
  const auto round2 = c.Tick(0.5);
  ASSERT_TRUE(round2) << RunPhaseName(c.phase());
  EXPECT_EQ(round2->round_id, 2u);
  EXPECT_EQ(round2->targets, std::vector<std::string>{"t2"});
  c.OnBid("r1", 2, "t2", {true, {"a", "b"}});
  c.OnBid("r2", 2, "t2", {true, {}});
  c.Tick(0.6);
  alloc = c.TakeAllocation();
  ASSERT_TRUE(alloc);
  EXPECT_EQ(alloc->epoch, 2u);
  EXPECT_EQ(alloc->assignments.queues.at("r1"), std::vector<std::string>{"t1"});
  EXPECT_EQ(alloc->assignments.queues.at("r2"), std::vector<std::string>{"t2"});
  c.OnAck("r1", 2, 1);
  c.OnAck("r2", 2, 1);
  c.Tick(0.7);
  EXPECT_TRUE(c.OnProgress("r1", "t1", P::kPicked, "", {}, 1, 0.8));
  EXPECT_TRUE(c.OnProgress("r2", "t2", P::kPicked, "", {}, 1, 0.9));
  c.Tick(1.0);
  EXPECT_EQ(c.phase(), RunPhase::kFinished);
  EXPECT_TRUE(c.success()) << c.summary();
  EXPECT_NE(c.summary().find("picked 2 of 2 targets"), std::string::npos) << c.summary();
  EXPECT_EQ(c.AddTargets({"a"}, 1.1), (Refusals{{"a", "the run has finished"}}));
}

// A restarted allocator takes up the dead one's state from its journal: the allocation in
// force goes out again under the same epoch, picks go on being counted, and the next
// allocation has a newer epoch. An agent that restarted meanwhile cannot accept what its
// predecessor bid for: its targets go to a new round.
TEST(RunCoordinatorTest, ARestoredCoordinatorGoesOnFromTheDurableState) {
  using P = RunCoordinator::Progress;
  RunCoordinator c({1.0, 3.0, 4.0, {}});
  AnnounceToTwo(c, {"t1", "t2"});
  c.OnBid("r1", 1, "t1", {true, {}});
  c.OnBid("r1", 1, "t2", {true, {"a", "b"}});
  c.OnBid("r2", 1, "t1", {true, {"a", "b"}});
  c.OnBid("r2", 1, "t2", {true, {}});
  c.Tick(0.3);
  ASSERT_TRUE(c.TakeAllocation());
  c.OnAck("r1", 1, 1);
  c.OnAck("r2", 1, 1);
  c.Tick(0.4);
  EXPECT_TRUE(c.OnProgress("r1", "t1", P::kPicked, "", {}, 1, 0.5));
  const nlohmann::json state = c.DurableState();

  // Through text, as the journal keeps it.
  RunCoordinator d({1.0, 3.0, 4.0, {}});
  d.Restore(nlohmann::json::parse(state.dump()), 10.0);
  EXPECT_EQ(d.phase(), RunPhase::kAllocated);
  EXPECT_EQ(d.targets().at("t1").status, TargetProgress::Status::kPicked);
  EXPECT_EQ(d.targets().at("t2").robot, "r2");
  const auto again = d.TakeAllocation();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->epoch, 1u) << "the same allocation, not a new one";
  EXPECT_EQ(again->assignments.queues.at("r2"), std::vector<std::string>{"t2"});
  d.OnScene({"r1", "r2"}, {"t1", "t2"}, kObjects, "d1", 10.0);  // ignored: known already
  d.OnAgent(Ready("r1"), 10.1);
  d.OnAgent(Ready("r2"), 10.1);
  d.OnAck("r1", 1, 1);
  d.OnAck("r2", 1, 1);
  d.Tick(10.2);
  EXPECT_EQ(d.phase(), RunPhase::kAllocated);
  EXPECT_TRUE(d.OnProgress("r2", "t2", P::kPicked, "", {}, 1, 10.3));
  d.Tick(10.4);
  EXPECT_EQ(d.phase(), RunPhase::kFinished);
  EXPECT_TRUE(d.success()) << d.summary();

  // r2 restarted while no allocator was there: a new round for t2, with a newer epoch.
  RunCoordinator e({1.0, 3.0, 4.0, {}});
  nlohmann::json before_pick = state;
  e.Restore(before_pick, 20.0);
  ASSERT_TRUE(e.TakeAllocation());
  e.OnAgent(Ready("r1"), 20.1);
  e.OnAgent({"r2", 2, true, "d1", 0}, 20.1);
  const auto round = e.Tick(20.2);
  ASSERT_TRUE(round) << RunPhaseName(e.phase());
  EXPECT_EQ(round->round_id, 2u);
  EXPECT_EQ(round->targets, std::vector<std::string>{"t2"});
  e.OnBid("r1", 2, "t2", {true, {"a"}});
  e.OnBid("r2", 2, "t2", {true, {}});
  e.Tick(20.3);
  const auto fresh = e.TakeAllocation();
  ASSERT_TRUE(fresh);
  EXPECT_EQ(fresh->epoch, 2u);

  RunCoordinator bad({});
  EXPECT_THROW(bad.Restore(nlohmann::json{{"scene_known", true}}, 0.0), std::runtime_error);
}

TEST(RunCoordinatorTest, BidsFromElsewhereAreRefused) {
  RunCoordinator c({});
  ASSERT_NO_FATAL_FAILURE(AnnounceToTwo(c, {"t1"}));
  EXPECT_NE(c.OnBid("r1", 2, "t1", {true, {}}).error().find("round 2"), std::string::npos);
  EXPECT_NE(c.OnBid("r9", 1, "t1", {true, {}}).error().find("not invited"), std::string::npos);
  EXPECT_NE(c.OnBid("r1", 1, "a", {true, {}}).error().find("not a target"), std::string::npos);
  EXPECT_NE(c.OnBid("r1", 1, "t1", {true, {"zz"}}).error().find("unknown object 'zz'"),
            std::string::npos);
  EXPECT_TRUE(c.bids().empty());
}

// An agent that drops out in the middle of a round, or is done with the round without
// bidding (its bids lost, say), is left out of it.
TEST(RunCoordinatorTest, LostAndSilentBiddersAreLeftOut) {
  RunCoordinator c({1.0, 3.0, 4.0, {}});
  c.OnScene({"r1", "r2", "r3"}, {"t1"}, kObjects, "d1", 0.0);
  for (const char* r : {"r1", "r2", "r3"}) c.OnAgent(Ready(r), 0.1);
  ASSERT_TRUE(c.Tick(0.2));
  c.OnAgent(Ready("r3", 1), 0.25);  // at round 1, not bidding
  c.OnBid("r2", 1, "t1", {true, {}});
  c.OnAgentLost("r2", 0.3);  // its bid goes with it
  c.OnBid("r1", 1, "t1", {true, {"a", "b"}});
  EXPECT_FALSE(c.Tick(3.0));
  EXPECT_EQ(c.phase(), RunPhase::kAnnounced) << "waiting for r3 until the bid timeout";
  c.Tick(4.2);
  ASSERT_EQ(c.phase(), RunPhase::kAllocated);
  const auto alloc = c.TakeAllocation();
  ASSERT_TRUE(alloc);
  EXPECT_EQ(alloc->assignments.queues.size(), 1u);
  EXPECT_EQ(alloc->assignments.assignments.at(0).robot, "r1");
  c.OnAck("r1", alloc->epoch, 1);
  c.Tick(4.3);
  EXPECT_TRUE(c.OnProgress("r1", "t1", RunCoordinator::Progress::kPicked, "", {"a", "b"}, 3, 4.4));
  EXPECT_TRUE(c.success()) << c.summary();
}

TEST(RunCoordinatorTest, NoBidsFailTheRound) {
  RunCoordinator c({1.0, 3.0, 2.0, {}});
  c.OnScene({"r1"}, {"t1"}, kObjects, "d1", 0.0);
  c.OnAgent(Ready("r1"), 0.1);
  ASSERT_TRUE(c.Tick(0.2));
  c.OnAgent(Ready("r1", 1), 1.0);  // done with round 1 without a bid
  c.Tick(2.3);
  EXPECT_EQ(c.phase(), RunPhase::kFinished);
  EXPECT_FALSE(c.success());
  EXPECT_NE(c.summary().find("no agent bid for every target within 2 s"), std::string::npos)
      << c.summary();
}

// Round 1 for t1 and t2, both robots able to pick both without moving anything, allocated
// at 0.3 s.
void AllocateTwoToTwo(RunCoordinator& c) {
  ASSERT_NO_FATAL_FAILURE(AnnounceToTwo(c, {"t1", "t2"}));
  for (const char* r : {"r1", "r2"}) {
    c.OnBid(r, 1, "t1", {true, {}});
    c.OnBid(r, 1, "t2", {true, {}});
  }
  c.Tick(0.3);
  ASSERT_TRUE(c.TakeAllocation());
}

// A robot with tasks lost before it accepted them: a new round among the others.
TEST(RunCoordinatorTest, AllocatedAgentLostStartsANewRound) {
  RunCoordinator c({1.0, 3.0, 4.0, {}});
  ASSERT_NO_FATAL_FAILURE(AllocateTwoToTwo(c));
  c.OnAck("r1", 1, 1);
  c.OnAgentLost("r2", 0.4);
  const auto again = c.Tick(0.5);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->round_id, 2u);
  EXPECT_EQ(again->robots, std::vector<std::string>{"r1"});
  c.OnBid("r1", 2, "t1", {true, {}});
  c.OnBid("r1", 2, "t2", {true, {}});
  c.Tick(0.6);
  const auto alloc = c.TakeAllocation();
  ASSERT_TRUE(alloc);
  EXPECT_EQ(alloc->epoch, 2u);
  EXPECT_EQ(alloc->assignments.queues.at("r1").size(), 2u);
}

// An agent whose participant is alive but whose status stopped (a hung coordination loop)
// is treated as gone once its last status is older than the timeout: its targets go to a
// new round. Its status coming back readmits it.
TEST(RunCoordinatorTest, AnAgentWhoseStatusStopsIsTreatedAsGone) {
  RunCoordinator c({1.0, 3.0, 4.0, {}});
  ASSERT_NO_FATAL_FAILURE(AllocateTwoToTwo(c));
  c.OnAck("r1", 1, 1);
  c.OnAck("r2", 1, 1);
  c.Tick(0.4);
  // r1 keeps writing its status every second; r2's stops after 1.0 s.
  for (double t = 1.0; t <= 6.0; t += 1.0) {
    c.OnAgent(Ready("r1", 1), t);
    if (t <= 1.0) c.OnAgent(Ready("r2", 1), t);
    const auto silent = c.ExpireSilentAgents(t + 0.05, 5.0);
    if (t < 6.0) {
      EXPECT_TRUE(silent.empty()) << t;
    } else {
      EXPECT_EQ(silent, std::vector<std::string>{"r2"});
    }
  }
  EXPECT_EQ(c.LiveAgents(), std::vector<std::string>{"r1"});
  const auto again = c.Tick(6.1);
  ASSERT_TRUE(again) << RunPhaseName(c.phase());
  EXPECT_EQ(again->round_id, 2u);
  EXPECT_EQ(again->robots, std::vector<std::string>{"r1"});
  EXPECT_TRUE(c.ExpireSilentAgents(6.2, 5.0).empty()) << "reported once";
  c.OnAgent(Ready("r2", 1), 7.0);  // it runs again
  EXPECT_EQ(c.LiveAgents(), (std::vector<std::string>{"r1", "r2"}));
}

// A restarted agent (a new epoch) is a new process: the old one's tasks and acceptance
// do not carry over.
TEST(RunCoordinatorTest, AnAgentRestartedUnderTheSameIdIsANewProcess) {
  RunCoordinator c({1.0, 3.0, 4.0, {}});
  ASSERT_NO_FATAL_FAILURE(AnnounceToTwo(c, {"t1"}));
  c.OnBid("r1", 1, "t1", {true, {}});
  c.OnBid("r2", 1, "t1", {true, {"a"}});
  c.Tick(0.3);
  ASSERT_EQ(c.phase(), RunPhase::kAllocated);
  c.OnAck("r2", 1, 2);  // another process of r2: ignored
  c.OnAck("r1", 1, 1);
  c.OnAck("r2", 1, 1);
  AgentInfo again = Ready("r2");
  again.epoch = 2;
  c.OnAgent(again, 0.35);  // but r2 restarted before the round was over
  const auto round = c.Tick(0.4);
  ASSERT_TRUE(round) << RunPhaseName(c.phase());
  EXPECT_EQ(round->round_id, 2u);
}

// Every invited agent gone before bidding: a new round with whoever is ready.
TEST(RunCoordinatorTest, AllBiddersGoneStartsANewRound) {
  RunCoordinator c({0.5, 3.0, 4.0, {}});
  c.OnScene({"r1", "r2"}, {"t1"}, kObjects, "d1", 0.0);
  c.OnAgent(Ready("r1"), 0.1);
  ASSERT_TRUE(c.Tick(0.6));
  c.OnAgent(Ready("r2"), 0.7);
  c.OnAgentLost("r1", 0.8);
  c.Tick(0.9);
  const auto round = c.Tick(1.0);
  ASSERT_TRUE(round);
  EXPECT_EQ(round->robots, std::vector<std::string>{"r2"});
}

// Deferred: the caller searches outside its lock; an answer for a round that moved on
// is dropped.
TEST(RunCoordinatorTest, DeferredAllocationIsInstalledForItsRoundOnly) {
  RunCoordinator::Options o{1.0, 3.0, 4.0, {}};
  o.defer_allocation = true;
  RunCoordinator c(o);
  ASSERT_NO_FATAL_FAILURE(AnnounceToTwo(c, {"t1"}));
  c.OnBid("r1", 1, "t1", {true, {}});
  c.OnBid("r2", 1, "t1", {true, {"a"}});
  c.Tick(0.3);
  EXPECT_EQ(c.phase(), RunPhase::kAnnounced) << "nothing computed inside Tick";
  auto problem = c.TakeProblem();
  ASSERT_TRUE(problem);
  EXPECT_FALSE(c.TakeProblem());
  EXPECT_FALSE(c.Tick(0.4)) << "no new round while it is being searched";
  c.Install(problem->first, problem->second.robots, Allocate(problem->second), 0.5);
  EXPECT_EQ(c.phase(), RunPhase::kAllocated);
  ASSERT_TRUE(c.TakeAllocation());
  // r2 lost before accepting: round 2; an answer for round 1 arriving now is dropped.
  c.OnAgentLost("r2", 0.6);
  ASSERT_TRUE(c.Tick(0.7));
  c.Install(1, {"r1"}, Allocate(problem->second), 0.8);
  EXPECT_EQ(c.phase(), RunPhase::kAnnounced);
  EXPECT_FALSE(c.TakeAllocation());
}

// An agent that comes after the announcement is not in the round.
TEST(RunCoordinatorTest, LateAgentWaitsForTheNextRound) {
  RunCoordinator c({0.5, 3.0, 4.0, {}});
  c.OnScene({"r1", "r2"}, {"t1"}, kObjects, "d1", 0.0);
  c.OnAgent(Ready("r1"), 0.1);
  ASSERT_TRUE(c.Tick(0.6));
  c.OnAgent(Ready("r2"), 0.7);
  EXPECT_NE(c.OnBid("r2", 1, "t1", {true, {}}).error().find("not invited"), std::string::npos);
  c.OnBid("r1", 1, "t1", {true, {}});
  c.Tick(0.8);
  EXPECT_EQ(c.phase(), RunPhase::kAllocated);
}

TEST(RunCoordinatorTest, StartsWithTheReadyAgentsAfterTheWait) {
  RunCoordinator c({5.0, 5.0, 15.0, {}});
  c.OnScene({"r1", "r2"}, {"t1"}, kObjects, "d1", 0.0);
  c.OnAgent(Ready("r1"), 0.5);
  EXPECT_FALSE(c.Tick(4.9));
  const auto a = c.Tick(5.0);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->robots, std::vector<std::string>{"r1"});
}

TEST(RunCoordinatorTest, FailsWhenNoAgentComes) {
  RunCoordinator c({2.0, 5.0, 15.0, {}});
  c.OnScene({"r1"}, {"t1"}, kObjects, "d1", 0.0);
  c.OnAgent({"r1", 1, true, "other-digest", 0}, 0.5);  // a different scene: not ready
  EXPECT_FALSE(c.Tick(2.0));
  EXPECT_EQ(c.phase(), RunPhase::kFinished);
  EXPECT_FALSE(c.success());
  EXPECT_NE(c.summary().find("no agent"), std::string::npos);
}

using Unacknowledged = std::vector<std::pair<std::string, std::uint64_t>>;

// Overload slows a run down; it never ends it: an allocation not acknowledged in time is
// sent again, and again, for as long as its agent lives.
TEST(RunCoordinatorTest, AnUnacknowledgedAllocationIsSentAgainWhileItsAgentLives) {
  RunCoordinator c({1.0, 3.0, 4.0, {}});
  c.OnScene({"r1"}, {"t1"}, kObjects, "d1", 0.0);
  c.OnAgent(Ready("r1"), 0.1);
  ASSERT_TRUE(c.Tick(0.2));
  c.OnBid("r1", 1, "t1", {true, {}});
  c.Tick(0.3);
  ASSERT_EQ(c.phase(), RunPhase::kAllocated);
  ASSERT_TRUE(c.TakeAllocation());
  c.MarkPublished(0.3);
  c.Tick(3.2);
  EXPECT_FALSE(c.TakeAllocation()) << "not due again yet";
  EXPECT_TRUE(c.TakeUnacknowledged().empty());
  int sent = 0;
  for (double t = 3.4; t < 30; t += 3.1, ++sent) {
    c.OnAgent(Ready("r1"), t);  // its status keeps coming
    c.Tick(t);
    ASSERT_EQ(c.phase(), RunPhase::kAllocated) << t << ": " << c.summary();
    const auto again = c.TakeAllocation();
    ASSERT_TRUE(again) << t;
    EXPECT_EQ(again->epoch, 1u) << "the same allocation";
    EXPECT_EQ(c.TakeUnacknowledged(), (Unacknowledged{{"r1", 1}}));
    c.MarkPublished(t);
  }
  EXPECT_EQ(sent, 9);
  EXPECT_EQ(c.resent(), 9u);
  c.OnAck("r1", 1, 1);
  c.Tick(30.1);
  EXPECT_FALSE(c.TakeAllocation()) << "accepted";
  EXPECT_TRUE(c.OnProgress("r1", "t1", RunCoordinator::Progress::kPicked, "", {}, 1, 30.2));
  EXPECT_TRUE(c.success()) << c.summary();
}

// An agent alive but slow to acknowledge keeps its targets while the others go on with
// theirs; no new round takes them away.
TEST(RunCoordinatorTest, AnAgentSlowToAcknowledgeKeepsItsTargets) {
  RunCoordinator c({1.0, 3.0, 4.0, {}});
  ASSERT_NO_FATAL_FAILURE(AllocateTwoToTwo(c));
  const std::string r1_target = c.targets().at("t1").robot == "r1" ? "t1" : "t2";
  const std::string r2_target = r1_target == "t1" ? "t2" : "t1";
  c.MarkPublished(0.3);
  c.OnAck("r1", 1, 1);
  c.Tick(3.4);
  EXPECT_EQ(c.TakeUnacknowledged(), (Unacknowledged{{"r2", 1}}));
  EXPECT_TRUE(c.TakeAllocation()) << "sent again";
  c.MarkPublished(3.4);
  EXPECT_TRUE(c.OnProgress("r1", r1_target, RunCoordinator::Progress::kPicked, "", {}, 1, 4.0));
  EXPECT_FALSE(c.Tick(4.1)) << "no new round";
  EXPECT_EQ(c.targets().at(r2_target).robot, "r2");
  EXPECT_EQ(c.targets().at(r2_target).status, TargetProgress::Status::kAssigned);
  c.OnAck("r2", 1, 1);
  c.Tick(6.0);
  EXPECT_TRUE(c.TakeUnacknowledged().empty());
  EXPECT_TRUE(c.OnProgress("r2", r2_target, RunCoordinator::Progress::kPicked, "", {}, 1, 7.0));
  EXPECT_TRUE(c.success()) << c.summary();
  EXPECT_EQ(c.resent(), 1u);
}

// Slow and hung stay distinct: an agent whose status stops is not waited for; its targets
// go to a new round among the others.
TEST(RunCoordinatorTest, AnAgentThatStopsWithoutAcknowledgingIsNotWaitedFor) {
  RunCoordinator c({1.0, 3.0, 4.0, {}});
  ASSERT_NO_FATAL_FAILURE(AllocateTwoToTwo(c));
  c.MarkPublished(0.3);
  c.OnAck("r1", 1, 1);
  for (double t = 1.0; t <= 5.0; t += 1.0) {
    c.OnAgent(Ready("r1"), t);
    if (t <= 1.0) c.OnAgent(Ready("r2"), t);
    EXPECT_TRUE(c.ExpireSilentAgents(t + 0.05, 5.0).empty());
    EXPECT_FALSE(c.Tick(t + 0.05));
  }
  c.OnAgent(Ready("r1"), 6.0);
  EXPECT_EQ(c.ExpireSilentAgents(6.05, 5.0), std::vector<std::string>{"r2"});
  EXPECT_EQ(c.LiveAgents(), std::vector<std::string>{"r1"});
  const auto again = c.Tick(6.1);
  ASSERT_TRUE(again) << RunPhaseName(c.phase());
  EXPECT_EQ(again->robots, std::vector<std::string>{"r1"});
  EXPECT_EQ(again->targets.size(), 1u) << "r2's target only; r1 keeps its own";
}

// Past the bid timeout, an agent alive that may still bid is waited for (obstacle
// selection is slow on a busy machine): one not at the round yet, or bidding; one done
// with the round without its bids is left out.
TEST(RunCoordinatorTest, ABidderStillBiddingIsWaitedForPastTheBidTimeout) {
  RunCoordinator c({1.0, 3.0, 4.0, {}});
  c.OnScene({"r1", "r2", "r3"}, {"t1"}, kObjects, "d1", 0.0);
  for (const char* r : {"r1", "r2", "r3"}) c.OnAgent(Ready(r), 0.1);
  ASSERT_TRUE(c.Tick(0.2));
  c.OnBid("r1", 1, "t1", {true, {"a", "b"}});
  AgentInfo bidding = Ready("r2", 1);
  bidding.bidding = true;
  AgentInfo done = Ready("r3", 1);  // saw the round, bids nothing (lost, say)
  for (double t = 1.0; t < 20; t += 1.0) {
    // r2 reads the announcement late (its status shows an older round), then bids.
    c.OnAgent(t < 10 ? Ready("r2", 0) : bidding, t);
    c.OnAgent(done, t);
    EXPECT_FALSE(c.Tick(t + 0.05));
    ASSERT_EQ(c.phase(), RunPhase::kAnnounced) << t;
  }
  c.OnBid("r2", 1, "t1", {true, {}});
  bidding.bidding = false;
  c.OnAgent(bidding, 20.0);
  c.Tick(20.1);
  ASSERT_EQ(c.phase(), RunPhase::kAllocated);
  const auto alloc = c.TakeAllocation();
  ASSERT_TRUE(alloc);
  EXPECT_EQ(alloc->assignments.assignments.at(0).robot, "r2") << "its bid counted";
}

TEST(RunCoordinatorTest, IgnoresAgentsOfRobotsNotInTheScene) {
  RunCoordinator c({});
  c.OnAgent(Ready("r9"), 0.0);
  c.OnScene({"r1"}, {"t1"}, kObjects, "d1", 0.1);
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
  c.OnScene({"r1"}, {"t1"}, kObjects, "d1", 0.0);
  c.OnAgent(Ready("r1"), 0.1);
  const auto rev = c.revision();
  c.OnAgent(Ready("r1"), 0.2);  // a heartbeat
  EXPECT_EQ(c.revision(), rev);
}

}  // namespace
}  // namespace mrtmp::allocator
