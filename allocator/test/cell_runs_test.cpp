#include "mrtmp/allocator/cell_runs.h"

#include <algorithm>

#include <gtest/gtest.h>

namespace mrtmp::allocator {
namespace {

using P = RunCoordinator::Progress;

const std::set<std::string> kCellObjects = {"t1", "t2", "a", "b", "c"};
// Two tables with two robots each; "c" lies on a third table no robot works at.
const WorkCells kCells{
    {{"r1", "cell1"}, {"r2", "cell1"}, {"r3", "cell2"}, {"r4", "cell2"}},
    {{"t1", "cell1"}, {"a", "cell1"}, {"t2", "cell2"}, {"b", "cell2"}, {"c", "cell3"}},
    {}};

AgentInfo ReadyAgent(const std::string& id) { return {id, 1, true, "d1", 0}; }

RunCoordinator::Options Quick() {
  RunCoordinator::Options o;
  o.agent_wait = 1.0;
  o.ack_timeout = 3.0;
  o.bid_timeout = 4.0;
  return o;
}

void Scene(CellRuns& runs, std::vector<std::string> targets = {"t1", "t2"}) {
  runs.OnScene({"r1", "r2", "r3", "r4"}, targets, kCellObjects, "d1", 0.0, kCells);
}

// Cell1's round 1, announced already, allocates t1 to r1 (r2 cannot reach it) at `now`,
// and both agents accept it.
void AllocateT1ToR1(CellRuns& runs, double now) {
  runs.OnBid("r1", 1, "t1", {true, {}});
  runs.OnBid("r2", 1, "t1", {false, {}});
  runs.Tick(now);
  ASSERT_TRUE(runs.TakeAllocation());
  runs.MarkPublished(now);
  runs.OnAck("r1", 1, 1);
  runs.OnAck("r2", 1, 1);
  runs.Tick(now + 0.1);
}

bool Assigned(const RunCoordinator::Allocation& a, const std::string& target) {
  return std::any_of(a.assignments.assignments.begin(), a.assignments.assignments.end(),
                     [&](const Assignment& s) { return s.target == target; });
}

// A cell's round starts as soon as its own agents are ready, is allocated as soon as they
// have bid, and never waits for another cell's slow bidder; the allocations go out merged,
// under epochs that only grow.
TEST(CellRunsTest, EachCellRunsItsOwnRounds) {
  CellRuns runs(Quick());
  runs.OnAgent(ReadyAgent("r1"), 0.0);  // before the world: kept, then given to its cell
  Scene(runs);
  EXPECT_EQ(runs.cells(), (std::vector<std::string>{"cell1", "cell2"}));
  runs.OnAgent(ReadyAgent("r2"), 0.1);
  auto first = runs.Tick(0.2);
  ASSERT_EQ(first.size(), 1u) << "cell1 does not wait for cell2's agents";
  EXPECT_EQ(first[0].round_id, 1u);
  EXPECT_EQ(first[0].targets, std::vector<std::string>{"t1"});
  EXPECT_EQ(first[0].robots, (std::vector<std::string>{"r1", "r2"}));
  runs.OnAgent(ReadyAgent("r3"), 0.3);
  runs.OnAgent(ReadyAgent("r4"), 0.3);
  auto second = runs.Tick(0.4);
  ASSERT_EQ(second.size(), 1u) << "cell2's round while cell1's waits for its bids";
  EXPECT_EQ(second[0].round_id, 2u);
  EXPECT_EQ(second[0].targets, std::vector<std::string>{"t2"});
  EXPECT_EQ(second[0].robots, (std::vector<std::string>{"r3", "r4"}));
  EXPECT_EQ(runs.phase(), RunPhase::kAnnounced);
  EXPECT_FALSE(runs.OnBid("r3", 1, "t1", {true, {}})) << "another cell's round";
  EXPECT_NE(runs.OnBid("r9", 1, "t1", {true, {}}).error().find("no cell"), std::string::npos);

  EXPECT_TRUE(runs.OnBid("r1", 1, "t1", {true, {}}));
  EXPECT_TRUE(runs.OnBid("r2", 1, "t1", {false, {}}));
  EXPECT_TRUE(runs.OnBid("r3", 2, "t2", {true, {"b"}}));  // r4 is slow
  EXPECT_TRUE(runs.Tick(0.5).empty());
  const auto one = runs.TakeAllocation();
  ASSERT_TRUE(one) << "cell1 is allocated while cell2 still waits for r4";
  EXPECT_EQ(one->epoch, 1u);
  EXPECT_TRUE(Assigned(*one, "t1"));
  EXPECT_FALSE(Assigned(*one, "t2"));
  runs.MarkPublished(0.5);
  EXPECT_FALSE(runs.TakeAllocation()) << "handed out once";
  runs.OnAck("r1", 1, 1);
  runs.OnAck("r2", 1, 1);
  runs.Tick(0.6);
  EXPECT_EQ(runs.cell("cell1").round_times().accepted, 0.6);
  // The run's round times: cell1's accepted round, not cell2's newer one still bidding.
  EXPECT_EQ(runs.round_times().accepted, 0.6);
  EXPECT_EQ(runs.round_times().announced, 0.2);
  EXPECT_TRUE(runs.OnProgress("r1", "t1", P::kPicked, "", {}, 1, 0.7));

  EXPECT_TRUE(runs.OnBid("r4", 2, "t2", {true, {}}));
  runs.Tick(0.8);
  const auto two = runs.TakeAllocation();
  ASSERT_TRUE(two);
  EXPECT_EQ(two->epoch, 2u);
  EXPECT_EQ(two->round_id, 2u);
  EXPECT_TRUE(Assigned(*two, "t1")) << "picked: it stands in the merged allocation";
  EXPECT_TRUE(Assigned(*two, "t2"));
  // Each item keeps the epoch of its own cell's allocation: cell1's agents find nothing new.
  EXPECT_EQ(two->target_epochs, (std::map<std::string, std::uint64_t>{{"t1", 1}, {"t2", 2}}));
  EXPECT_EQ(two->assignments.queues.at("r1"), std::vector<std::string>{"t1"});
  runs.MarkPublished(0.8);
  // The agents answer the newest epoch they heard; cell2's agents accept it.
  runs.OnAck("r3", 2, 1);
  runs.OnAck("r4", 2, 1);
  runs.Tick(0.9);
  EXPECT_EQ(runs.cell("cell2").round_times().accepted, 0.9);
  EXPECT_EQ(runs.round_times().accepted, 0.9);
  const std::string picker = runs.targets().at("t2").robot;
  EXPECT_TRUE(runs.OnProgress(picker, "t2", P::kPicked, "", {"b"}, 2, 1.0));
  runs.Tick(1.1);
  EXPECT_EQ(runs.phase(), RunPhase::kFinished);
  EXPECT_TRUE(runs.success()) << runs.summary();
  EXPECT_EQ(runs.summary(), "picked 2 of 2 targets: t1 by r1 (0 re-arranged), t2 by " + picker +
                                " (1 re-arranged)");
  EXPECT_EQ(runs.round_id(), 2u);
  EXPECT_EQ(runs.epoch(), 2u);
}

// Each cell's agents rebuild the scene of their own cell's objects: a cell takes its agents
// as ready when they have its digest, not the whole scene's.
TEST(CellRunsTest, EachCellWantsItsOwnDigestOfItsAgents) {
  CellRuns runs(Quick());
  WorkCells cells = kCells;
  cells.digests = {{"cell1", "c1"}, {"cell2", "c2"}};
  runs.OnScene({"r1", "r2", "r3", "r4"}, {"t1", "t2"}, kCellObjects, "d1", 0.0, cells);
  for (const char* r : {"r1", "r2"}) runs.OnAgent({r, 1, true, "c1", 0}, 0.1);
  for (const char* r : {"r3", "r4"}) runs.OnAgent({r, 1, true, "d1", 0}, 0.1);
  auto first = runs.Tick(0.2);
  ASSERT_EQ(first.size(), 1u) << "cell2's agents have the wrong scene";
  EXPECT_EQ(first[0].robots, (std::vector<std::string>{"r1", "r2"}));
  for (const char* r : {"r3", "r4"}) runs.OnAgent({r, 1, true, "c2", 0}, 0.3);
  auto second = runs.Tick(0.4);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].robots, (std::vector<std::string>{"r3", "r4"}));
}

// The agents of a cell never come: that cell's targets fail, saying why, and the other
// cell picks its own. A target on a table no robot works at fails at once.
TEST(CellRunsTest, ACellWithoutAgentsFailsItsOwnTargetsOnly) {
  CellRuns runs(Quick());
  Scene(runs, {"t1", "t2", "c"});
  EXPECT_EQ(runs.targets().at("c").status, TargetProgress::Status::kFailed);
  EXPECT_EQ(runs.targets().at("c").reason, "on table 'cell3', where no robot works");
  runs.OnAgent(ReadyAgent("r1"), 0.1);
  runs.OnAgent(ReadyAgent("r2"), 0.1);
  ASSERT_EQ(runs.Tick(0.2).size(), 1u);
  ASSERT_NO_FATAL_FAILURE(AllocateT1ToR1(runs, 0.3));
  EXPECT_TRUE(runs.OnProgress("r1", "t1", P::kPicked, "", {}, 1, 0.5));
  runs.Tick(0.6);
  EXPECT_NE(runs.phase(), RunPhase::kFinished) << "cell2 still waits for its agents";
  runs.Tick(1.2);
  EXPECT_EQ(runs.phase(), RunPhase::kFinished);
  EXPECT_FALSE(runs.success());
  EXPECT_EQ(runs.targets().at("t2").status, TargetProgress::Status::kFailed);
  EXPECT_EQ(runs.summary(),
            "picked 1 of 3 targets: t1 by r1 (0 re-arranged); failed: c: on table 'cell3', where "
            "no robot works; t2: no agent with the scene joined within 1 s (robots: r3, r4)");
}

// A target that failed, or went back to a round, is not handed out again when another
// cell's allocation goes out meanwhile.
TEST(CellRunsTest, AFailedAssignmentIsNotHandedOutAgainWithAnotherCellsAllocation) {
  CellRuns runs(Quick());
  Scene(runs);
  for (const char* r : {"r1", "r2", "r3", "r4"}) runs.OnAgent(ReadyAgent(r), 0.1);
  ASSERT_EQ(runs.Tick(0.2).size(), 2u) << "both cells at once";
  ASSERT_NO_FATAL_FAILURE(AllocateT1ToR1(runs, 0.3));
  EXPECT_TRUE(runs.OnProgress("r1", "t1", P::kFailed, "blocked", {}, 1, 0.5));
  const auto retry = runs.Tick(0.6);
  ASSERT_EQ(retry.size(), 1u);
  EXPECT_EQ(retry[0].round_id, 3u);
  EXPECT_EQ(retry[0].targets, std::vector<std::string>{"t1"});
  runs.OnBid("r3", 2, "t2", {true, {}});
  runs.OnBid("r4", 2, "t2", {true, {}});
  runs.Tick(0.7);
  const auto merged = runs.TakeAllocation();
  ASSERT_TRUE(merged);
  EXPECT_EQ(merged->epoch, 2u);
  EXPECT_TRUE(Assigned(*merged, "t2"));
  EXPECT_FALSE(Assigned(*merged, "t1")) << "t1 waits for round 3";
}

// The agents answer the newest epoch they heard: a later epoch, made by another cell's
// round, accepts a cell's allocation too; an epoch older than the cell's own, or one never
// issued, does not.
TEST(CellRunsTest, AnAcknowledgementOfALaterEpochAcceptsACellsAllocation) {
  CellRuns runs(Quick());
  Scene(runs);
  for (const char* r : {"r1", "r2", "r3", "r4"}) runs.OnAgent(ReadyAgent(r), 0.1);
  ASSERT_EQ(runs.Tick(0.2).size(), 2u);
  runs.OnBid("r1", 1, "t1", {true, {}});
  runs.OnBid("r2", 1, "t1", {true, {}});
  runs.OnBid("r3", 2, "t2", {true, {}});
  runs.OnBid("r4", 2, "t2", {true, {}});
  runs.Tick(0.3);
  const auto both = runs.TakeAllocation();
  ASSERT_TRUE(both);
  EXPECT_EQ(both->epoch, 2u) << "cell1 installed epoch 1, cell2 epoch 2: one publication";
  runs.MarkPublished(0.3);
  runs.OnAck("r1", 3, 1);  // never issued
  runs.OnAck("r2", 3, 1);
  runs.Tick(0.4);
  EXPECT_LT(runs.cell("cell1").round_times().accepted, 0) << "epoch 3 was never issued";
  runs.OnAck("r1", 2, 1);
  runs.OnAck("r2", 2, 1);
  runs.OnAck("r3", 1, 1);  // older than cell2's own
  runs.OnAck("r4", 1, 1);
  runs.Tick(0.5);
  EXPECT_EQ(runs.cell("cell1").round_times().accepted, 0.5) << "epoch 2 holds cell1's epoch 1";
  EXPECT_LT(runs.cell("cell2").round_times().accepted, 0);
  runs.OnAck("r3", 2, 1);
  runs.OnAck("r4", 2, 1);
  runs.Tick(0.6);
  EXPECT_EQ(runs.cell("cell2").round_times().accepted, 0.6);
}

// A cell without targets is done at once and holds nothing up; targets added to it later
// get a round of their own.
TEST(CellRunsTest, ACellWithoutTargetsIsDoneUntilSomeAreAdded) {
  CellRuns runs(Quick());
  Scene(runs, {"t1"});
  EXPECT_EQ(runs.cell("cell2").phase(), RunPhase::kFinished);
  for (const char* r : {"r1", "r2", "r3", "r4"}) runs.OnAgent(ReadyAgent(r), 0.1);
  const auto first = runs.Tick(0.2);
  ASSERT_EQ(first.size(), 1u) << "no empty round for cell2";
  EXPECT_EQ(first[0].robots, (std::vector<std::string>{"r1", "r2"}));
  EXPECT_TRUE(runs.AddTargets({"b"}, 0.3).empty());
  const auto second = runs.Tick(0.4);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].targets, std::vector<std::string>{"b"});
  EXPECT_EQ(second[0].robots, (std::vector<std::string>{"r3", "r4"}));
}

// A restarted allocator takes up every cell where it stood; rounds and epochs go on from
// the journal's.
TEST(CellRunsTest, ARestartedAllocatorGoesOnInEveryCell) {
  CellRuns runs(Quick());
  Scene(runs, {"t1", "t2", "c"});
  for (const char* r : {"r1", "r2", "r3", "r4"}) runs.OnAgent(ReadyAgent(r), 0.1);
  ASSERT_EQ(runs.Tick(0.2).size(), 2u);
  ASSERT_NO_FATAL_FAILURE(AllocateT1ToR1(runs, 0.3));
  const std::string picker = runs.targets().at("t1").robot;
  ASSERT_TRUE(runs.OnProgress(picker, "t1", P::kPicked, "", {}, 1, 0.5));
  ASSERT_EQ(runs.cell("cell1").phase(), RunPhase::kFinished);
  const nlohmann::json state = runs.DurableState();

  CellRuns restored(Quick());
  restored.Restore(state, 5.0);
  EXPECT_EQ(restored.DurableState(), state);
  EXPECT_EQ(restored.cells(), (std::vector<std::string>{"cell1", "cell2"}));
  EXPECT_EQ(restored.round_id(), 2u);
  EXPECT_EQ(restored.epoch(), 1u);
  EXPECT_EQ(restored.targets().at("c").status, TargetProgress::Status::kFailed);
  EXPECT_EQ(restored.cell("cell1").phase(), RunPhase::kFinished);
  EXPECT_EQ(restored.targets().at("t1").status, TargetProgress::Status::kPicked);
  ASSERT_TRUE(restored.cell("cell1").allocation()) << "a finished cell keeps its allocation";
  EXPECT_EQ(restored.cell("cell1").allocation()->epoch, 1u);
  for (const char* r : {"r1", "r2", "r3", "r4"}) restored.OnAgent(ReadyAgent(r), 5.1);
  const auto next = restored.Tick(5.2);
  ASSERT_EQ(next.size(), 1u) << "cell2 announces its target again";
  EXPECT_EQ(next[0].round_id, 3u);
  EXPECT_EQ(next[0].targets, std::vector<std::string>{"t2"});
  EXPECT_THROW(restored.Restore({{"cells", {{"cell1", 1}}}}, 6.0), std::runtime_error);
  EXPECT_EQ(restored.cells(), (std::vector<std::string>{"cell1", "cell2"})) << "left as it was";
}

// A cell that is done takes new targets while another cell still works; targets of other
// tables, and ids that are no object, are refused with the reason.
TEST(CellRunsTest, ATargetAddedToACellThatIsDoneReopensIt) {
  CellRuns runs(Quick());
  Scene(runs);
  for (const char* r : {"r1", "r2", "r3", "r4"}) runs.OnAgent(ReadyAgent(r), 0.1);
  ASSERT_EQ(runs.Tick(0.2).size(), 2u);
  ASSERT_NO_FATAL_FAILURE(AllocateT1ToR1(runs, 0.3));
  runs.OnProgress("r1", "t1", P::kPicked, "", {}, 1, 0.5);
  runs.Tick(0.6);
  ASSERT_EQ(runs.cell("cell1").phase(), RunPhase::kFinished);
  ASSERT_NE(runs.phase(), RunPhase::kFinished) << "cell2 goes on";
  const auto refused = runs.AddTargets({"a", "c", "zz", "t2"}, 0.7);
  ASSERT_EQ(refused.size(), 3u);
  EXPECT_EQ(refused[0], std::make_pair(std::string("c"),
                                       std::string("on table 'cell3', where no robot works")));
  EXPECT_EQ(refused[1].first, "zz");
  EXPECT_EQ(refused[2].first, "t2");
  EXPECT_NE(refused[2].second.find("already a target"), std::string::npos);
  const auto round = runs.Tick(0.8);
  ASSERT_EQ(round.size(), 1u);
  EXPECT_EQ(round[0].targets, std::vector<std::string>{"a"});
  EXPECT_EQ(round[0].robots, (std::vector<std::string>{"r1", "r2"}));
}

// One table: one course, and the journal keeps the form it had before work cells.
TEST(CellRunsTest, OneTableIsOneCourse) {
  CellRuns runs(Quick());
  runs.OnAgent(ReadyAgent("r9"), 0.0);
  runs.OnScene({"r1", "r2"}, {"t1"}, kCellObjects, "d1", 0.1);
  EXPECT_EQ(runs.cells(), std::vector<std::string>{""});
  EXPECT_EQ(runs.strangers(), std::set<std::string>{"r9"});
  EXPECT_FALSE(runs.DurableState().contains("cells"));
  EXPECT_EQ(runs.DurableState()["robots"], (std::vector<std::string>{"r1", "r2"}));
  runs.OnAgent(ReadyAgent("r1"), 0.2);
  runs.OnAgent(ReadyAgent("r2"), 0.2);
  const auto a = runs.Tick(0.3);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].robots, (std::vector<std::string>{"r1", "r2"}));
}

}  // namespace
}  // namespace mrtmp::allocator
