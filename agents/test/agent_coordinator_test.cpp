// The agent's course through a run, driven by events and a clock as the process would
// deliver them from its topics: waiting for the world, agreeing on the scene, rounds and
// bids, allocations and acknowledgements, revocation, liveness of the world, the
// allocator and the peers, and the exit codes.
#include "mrtmp/agents/agent_coordinator.h"

#include <gtest/gtest.h>

#include "mrtmp/common/process.h"
#include "mrtmp/common/robot_model.h"
#include "mrtmp/common/scene_generator.h"

namespace mrtmp::agents {
namespace {

using Step = AgentCoordinator::Step;
using Kind = AssignmentItem::Kind;

constexpr std::uint64_t kAllocator = 11;  // the allocator's incarnation

Scene Clutter() {
  ClutterOptions o;
  o.objects = 4;
  return GenerateClutterScene(o);  // robots r1, r2
}

// The world process's incarnation in its messages' headers.
constexpr std::uint64_t kWorldIncarnation = 5;

AgentCoordinator Make(const std::string& robot = "r1") {
  AgentCoordinator::Options o;
  o.wait = 30;
  o.silent_after = 5;
  o.where = " on domain 7";
  return AgentCoordinator(robot, 42, o);
}

// The world's scene news of `scene`, whole.
SceneNews NewsOf(const Scene& scene) {
  SceneNews news;
  news.statics = scene;
  for (const auto& o : scene.objects) news.object_ids.push_back(o.id);
  news.objects_expected = scene.objects.size();
  news.digest = SceneDigest(scene);
  return news;
}

// The scene and every object and arm of it, as the world publishes them, at time `now`.
void GiveWorld(AgentCoordinator& c, const Scene& scene, double now) {
  c.OnScene(NewsOf(scene), now);
  for (const auto& o : scene.objects) c.OnObject({o, ObjectStatus::kOnTable, "", 1});
  for (const auto& r : scene.robots) c.OnArm(r.id, {{"j"}, {0.1}, 0.08, "", 1}, 0);
  c.OnWorldStatus(1, 0, kWorldIncarnation);
}

// Ready and with an allocator: the state an agent is in when rounds start.
AgentCoordinator ReadyAgent(const std::string& robot = "r1") {
  AgentCoordinator c = Make(robot);
  c.Tick(0);
  GiveWorld(c, Clutter(), 0.1);
  c.OnRunStatus(false, false, "");
  c.Tick(0.2);
  return c;
}

AssignmentSet Allocation(std::uint64_t epoch, std::vector<AssignmentItem> items) {
  AssignmentSet a;
  a.round = epoch;
  a.epoch = epoch;
  a.mode = "greedy";
  for (auto& i : items) i.epoch = epoch;
  a.items = std::move(items);
  return a;
}

TEST(AgentCoordinatorTest, WithoutAWorldTheAgentFailsAfterItsWait) {
  AgentCoordinator c = Make();
  EXPECT_FALSE(c.Tick(0).done);
  EXPECT_FALSE(c.Tick(29).done);
  const Step s = c.Tick(31);
  EXPECT_TRUE(s.done);
  EXPECT_EQ(s.exit_code, kExitFailure);
  EXPECT_EQ(c.failure(), "no world on domain 7 within 30 s");
  EXPECT_EQ(c.activity(), AgentActivity::kFailed);
  EXPECT_EQ(c.Status().activity, AgentActivity::kFailed);
}

TEST(AgentCoordinatorTest, ASceneWithoutThisRobotIsAUsageError) {
  AgentCoordinator c = Make("r9");
  c.Tick(0);
  GiveWorld(c, Clutter(), 1);
  const Step s = c.Tick(2);
  EXPECT_TRUE(s.done);
  EXPECT_EQ(s.exit_code, kExitUsage);
  EXPECT_NE(c.failure().find("has no robot 'r9' (robots: r1, r2)"), std::string::npos)
      << c.failure();
}

TEST(AgentCoordinatorTest, ReadyOnceTheWholeSceneAgreesWithTheWorld) {
  AgentCoordinator c = Make();
  c.Tick(0);
  const Scene scene = Clutter();
  SceneNews news = NewsOf(scene);
  c.OnScene(news, 0.1);
  for (std::size_t i = 0; i + 1 < scene.objects.size(); ++i)
    c.OnObject({scene.objects[i], ObjectStatus::kOnTable, "", 3});
  c.OnArm("r1", {{"j"}, {0.1}, 0.08, "", 3}, 0);
  c.Tick(0.2);
  EXPECT_EQ(c.activity(), AgentActivity::kWaiting);  // an object missing
  EXPECT_FALSE(c.ready());
  c.OnObject({scene.objects.back(), ObjectStatus::kOnTable, "", 3});
  c.Tick(0.3);
  EXPECT_EQ(c.activity(), AgentActivity::kReady);
  EXPECT_TRUE(c.Status().scene_complete);
  EXPECT_EQ(c.Status().scene_digest, SceneDigest(scene));
  EXPECT_EQ(c.world_version(), 3u);
  // A scene that disagrees with what the world digested is refused.
  AgentCoordinator d = Make();
  d.Tick(0);
  news.digest = "not the digest";
  d.OnScene(news, 0.1);
  for (const auto& o : scene.objects) d.OnObject({o, ObjectStatus::kOnTable, "", 1});
  d.OnArm("r1", {{"j"}, {0.1}, 0.08, "", 1}, 0);
  EXPECT_TRUE(d.Tick(0.2).done);
  EXPECT_FALSE(d.failure().empty());
}

// The wire's records (what the agent's readers decode) are the same events.
TEST(AgentCoordinatorTest, TheWiresRecordsAreTheSameEvents) {
  AgentCoordinator c = Make();
  c.Tick(0);
  const Scene scene = Clutter();
  c.OnScene(NewsOf(scene), 0.1);
  for (const auto& o : scene.objects) {
    ObjectRecord r;
    r.object = o;
    r.status = o.id == scene.objects.front().id ? ObjectStatus::kHeld : ObjectStatus::kOnTable;
    r.held_by = r.status == ObjectStatus::kHeld ? "r1" : "";
    r.version = 4;
    c.On(r);
  }
  ArmReport arm;
  arm.robot_id = "r1";
  arm.joint_names = {"j"};
  arm.positions = {0.25};
  arm.gripper_width = 0.03;
  arm.held_object = scene.objects.front().id;
  arm.world_version = 5;
  arm.sim_time = 2.5;
  c.On(arm);
  WorldClock clock;
  clock.world_version = 7;
  clock.sim_time = 3.0;
  c.On(clock, kWorldIncarnation);
  c.Tick(0.2);
  EXPECT_TRUE(c.ready());
  EXPECT_EQ(c.world_version(), 7u);
  EXPECT_EQ(c.view().sim_time(), 3.0);
  const ObjectView* held = c.view().FindObject(scene.objects.front().id);
  ASSERT_NE(held, nullptr);
  EXPECT_EQ(held->status, ObjectStatus::kHeld);
  EXPECT_EQ(held->held_by, "r1");
  EXPECT_EQ(held->version, 4u);
  ASSERT_TRUE(c.view().own_arm());
  EXPECT_EQ(c.view().own_arm()->positions, std::vector<double>{0.25});
  EXPECT_EQ(c.view().own_arm()->gripper_width, 0.03);
  EXPECT_EQ(c.view().own_arm()->held_object, scene.objects.front().id);
  RunStatusReport run;
  run.phase = RunPhase::kAllocated;
  c.On(run);
  EXPECT_EQ(c.Report().at("received").at("allocator_seen"), true);
  EXPECT_FALSE(c.run_finished());
  run.phase = RunPhase::kFinished;
  run.success = true;
  run.summary = "all picked";
  c.On(run);
  EXPECT_TRUE(c.run_finished());
  const Step s = c.Tick(0.3);
  EXPECT_TRUE(s.done);
  EXPECT_EQ(s.exit_code, kExitOk);
}

// The world's results go to every agent: each keeps those of its own arm's commands in
// this incarnation (a restarted agent's request ids start again).
TEST(AgentCoordinatorTest, OnlyThisIncarnationsResultsAreKept) {
  AgentCoordinator c = Make("r1");  // incarnation 42
  const auto result = [](std::string robot, std::uint64_t epoch, std::uint64_t request) {
    ExecResult r;
    r.robot_id = std::move(robot);
    r.epoch = epoch;
    r.request_id = request;
    r.reason = "from " + r.robot_id;
    return r;
  };
  c.On(result("r2", 42, 1));  // another arm's
  c.On(result("r1", 41, 2));  // an earlier incarnation's
  EXPECT_TRUE(c.results().empty());
  c.On(result("r1", 42, 3));
  ASSERT_EQ(c.results().size(), 1u);
  EXPECT_EQ(c.results().at(3).reason, "from r1");
}

TEST(AgentCoordinatorTest, AnUnusableDescriptionFailsTheAgent) {
  AgentCoordinator c = Make();
  c.Tick(0);
  SceneNews news;
  news.statics = Clutter();
  news.description_error = "no joint";
  c.OnScene(news, 0.1);
  EXPECT_TRUE(c.Tick(0.2).done);
  EXPECT_EQ(c.failure(), "the world's description of this robot is unusable: no joint");
}

TEST(AgentCoordinatorTest, WithoutAnAllocatorTheAgentFailsAfterItsWait) {
  AgentCoordinator c = Make();
  c.Tick(0);
  GiveWorld(c, Clutter(), 0.1);
  EXPECT_FALSE(c.Tick(20).done);
  EXPECT_TRUE(c.Tick(31).done);
  EXPECT_EQ(c.failure(), "no allocator on domain 7 within 30 s");
}

// The allocator can only be heard once the scene came (the agent makes its participant
// then): a world that comes late leaves the allocator its whole wait.
TEST(AgentCoordinatorTest, TheAllocatorIsWaitedForFromTheScene) {
  AgentCoordinator c = Make();
  c.Tick(0);
  GiveWorld(c, Clutter(), 25);
  EXPECT_FALSE(c.Tick(50).done);
  EXPECT_TRUE(c.Tick(55.5).done);
  EXPECT_EQ(c.failure(), "no allocator on domain 7 within 30 s");
}

TEST(AgentCoordinatorTest, AnAllocatorGoneLongerThanTheWaitFailsTheAgent) {
  AgentCoordinator c = ReadyAgent();
  c.OnAllocatorLost(10);
  EXPECT_FALSE(c.Tick(35).done);
  c.OnRunStatus(false, false, "");  // back in time
  EXPECT_FALSE(c.Tick(45).done);
  c.OnAllocatorLost(50);
  EXPECT_FALSE(c.Tick(79).done);
  EXPECT_TRUE(c.Tick(81).done);
  EXPECT_EQ(c.failure(), "the allocator has been gone for 30 s");
}

TEST(AgentCoordinatorTest, AFinishedRunStopsTheAgentWithoutFailure) {
  AgentCoordinator c = ReadyAgent();
  c.OnRunStatus(true, true, "picked 2 of 2 targets");
  EXPECT_TRUE(c.Over());
  const Step s = c.Tick(1);
  EXPECT_TRUE(s.done);
  EXPECT_EQ(s.exit_code, kExitOk);
  EXPECT_EQ(c.activity(), AgentActivity::kStopping);
  EXPECT_EQ(c.Report()["received"]["run_outcome"]["summary"], "picked 2 of 2 targets");
  // Nothing more to start.
  EXPECT_FALSE(c.StartNext());
}

TEST(AgentCoordinatorTest, ARoundIsBidForOnceTheSceneIsReadyAndNewerRoundsEndOlderBids) {
  AgentCoordinator c = Make();
  c.Tick(0);
  c.OnRunStatus(false, false, "");
  c.OnAnnouncement(kAllocator, 1, {"t1", "t2"}, {"r1", "r2"});
  EXPECT_FALSE(c.Tick(0.1).bid);  // no scene yet: the round waits
  // Seen and not bid for yet: the status says bidding, so the allocator waits for it.
  EXPECT_EQ(c.Status().activity, AgentActivity::kBidding);
  EXPECT_EQ(c.Status().last_round, 1u);
  GiveWorld(c, Clutter(), 0.2);
  Step s = c.Tick(0.3);
  ASSERT_TRUE(s.bid);
  EXPECT_EQ(s.bid->first, 1u);
  EXPECT_EQ(s.bid->second, (std::vector<std::string>{"t1", "t2"}));
  EXPECT_EQ(c.activity(), AgentActivity::kBidding) << "from the hand-out on";
  EXPECT_FALSE(c.Tick(0.4).bid);  // asked once
  EXPECT_FALSE(c.Superseded(1));
  c.OnAnnouncement(kAllocator, 2, {"t2"}, {"r1", "r2"});
  EXPECT_TRUE(c.Superseded(1));
  EXPECT_FALSE(c.Tick(0.5).bid);  // not while bidding
  c.BiddingEnded();
  EXPECT_EQ(c.activity(), AgentActivity::kReady);
  s = c.Tick(0.6);
  ASSERT_TRUE(s.bid);
  EXPECT_EQ(s.bid->first, 2u);
  // A round without this robot, and an old round heard late, are not bid for.
  c.OnAnnouncement(kAllocator, 3, {"t3"}, {"r2"});
  c.OnAnnouncement(kAllocator, 1, {"t1"}, {"r1"});
  EXPECT_FALSE(c.Tick(0.7).bid);
  EXPECT_EQ(c.Status().last_round, 2u);
}

TEST(AgentCoordinatorTest, AnAllocationIsAcknowledgedAndWorkedThroughInQueueOrder) {
  AgentCoordinator c = ReadyAgent();
  c.OnAssignment(kAllocator,
                 Allocation(1, {{"t2", "r1", 1, Kind::kPick, {}, 1.0, 0},
                                {"t1", "r2", 0, Kind::kClear, {"o1", "o2"}, 0.5, 0},
                                {"t1", "r1", 0, Kind::kPick, {"o3"}, 0.5, 0},
                                {"t3", "r2", 1, Kind::kPick, {}, 1.0, 0}}));
  const Step s = c.Tick(1);
  ASSERT_TRUE(s.ack);
  EXPECT_EQ(*s.ack, 1u);
  EXPECT_FALSE(c.Tick(1.1).ack);  // once
  EXPECT_EQ(c.Report()["received"]["queue"], (std::vector<std::string>{"t1", "t2"}));
  auto first = c.StartNext();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->task.target, "t1");
  EXPECT_EQ(first->task.kind, Task::Kind::kPick);
  // The helper's share is left to the helper.
  EXPECT_EQ(first->task.leave, (std::set<std::string>{"o1", "o2"}));
  EXPECT_EQ(c.activity(), AgentActivity::kPlanning);
  EXPECT_EQ(c.Status().current_target, "t1");
  c.Finish(*first, true);
  c.EndCurrent();
  EXPECT_EQ(c.activity(), AgentActivity::kReady);
  auto second = c.StartNext();
  ASSERT_TRUE(second);
  EXPECT_EQ(second->task.target, "t2");
  c.Finish(*second, false);  // given up: not tried again under this allocation
  c.EndCurrent();
  EXPECT_FALSE(c.StartNext());
  // The same epoch again (sent again for want of an acknowledgement) is acknowledged again
  // and changes nothing else; an older one is ignored.
  c.OnAssignment(kAllocator, Allocation(1, {{"t9", "r1", 0, Kind::kPick, {}, 1.0, 0}}));
  const Step again = c.Tick(2);
  ASSERT_TRUE(again.ack);
  EXPECT_EQ(*again.ack, 1u);
  EXPECT_FALSE(c.StartNext());
  c.OnAssignment(kAllocator, Allocation(2, {}));
  EXPECT_TRUE(c.Tick(2.1).ack);
  c.OnAssignment(kAllocator, Allocation(1, {{"t9", "r1", 0, Kind::kPick, {}, 1.0, 0}}));
  EXPECT_FALSE(c.Tick(2.2).ack);
  EXPECT_FALSE(c.StartNext());
}

TEST(AgentCoordinatorTest, AClearingTaskForAnotherRobotsPickIsItsOwnTask) {
  AgentCoordinator c = ReadyAgent("r2");
  c.OnAssignment(kAllocator, Allocation(1, {{"t1", "r2", 0, Kind::kClear, {"o1"}, 0.5, 0},
                                            {"t1", "r1", 0, Kind::kPick, {}, 0.5, 0}}));
  const auto t = c.StartNext();
  ASSERT_TRUE(t);
  EXPECT_EQ(t->task.kind, Task::Kind::kClear);
  EXPECT_EQ(t->task.objects, (std::vector<std::string>{"o1"}));
  EXPECT_TRUE(c.Report()["received"]["queue"].empty());  // no target of its own to pick
}

TEST(AgentCoordinatorTest, ANewerAllocationWithoutTheCurrentTaskRevokesIt) {
  AgentCoordinator c = ReadyAgent();
  c.OnAssignment(kAllocator, Allocation(1, {{"t1", "r1", 0, Kind::kPick, {}, 1.0, 0}}));
  ASSERT_TRUE(c.StartNext());
  EXPECT_FALSE(c.Revoked());
  c.OnAssignment(kAllocator, Allocation(2, {{"t1", "r2", 0, Kind::kPick, {}, 1.0, 0}}));
  EXPECT_TRUE(c.Revoked());
  c.EndCurrent();
  EXPECT_FALSE(c.Revoked());
  EXPECT_FALSE(c.StartNext());
}

TEST(AgentCoordinatorTest, ARestartedAllocatorCountsItsEpochsAgain) {
  AgentCoordinator c = ReadyAgent();
  c.OnAssignment(kAllocator, Allocation(5, {{"t1", "r1", 0, Kind::kPick, {}, 1.0, 0}}));
  ASSERT_TRUE(c.Tick(1).ack);
  // A new incarnation starts from epoch 1: heard, acknowledged, worked through.
  c.OnAssignment(kAllocator + 1, Allocation(1, {{"t2", "r1", 0, Kind::kPick, {}, 1.0, 0}}));
  const Step s = c.Tick(2);
  ASSERT_TRUE(s.ack);
  EXPECT_EQ(*s.ack, 1u);
  const auto t = c.StartNext();
  ASSERT_TRUE(t);
  EXPECT_EQ(t->task.target, "t2");
  EXPECT_EQ(c.allocation_epoch(), 1u);
}

TEST(AgentCoordinatorTest, NoTaskStartsBeforeTheSceneIsReady) {
  AgentCoordinator c = Make();
  c.Tick(0);
  c.OnAssignment(kAllocator, Allocation(1, {{"t1", "r1", 0, Kind::kPick, {}, 1.0, 0}}));
  EXPECT_FALSE(c.StartNext());
  GiveWorld(c, Clutter(), 0.1);
  c.Tick(0.2);
  EXPECT_TRUE(c.StartNext());
}

// A peer whose status stops coming is taken for hung: this arm's claim no longer waits
// for its grant; once its status comes again, it does.
TEST(AgentCoordinatorTest, APeerSilentForLongerThanItsLimitIsNotWaitedFor) {
  AgentCoordinator c = ReadyAgent();
  c.OnPeerStatus("r2", 1);
  c.Tick(2);
  c.claims().Claim({Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones())});
  EXPECT_EQ(c.claims().Decide().verdict, MotionClaims::Verdict::kWait);
  c.Tick(5.5);
  EXPECT_EQ(c.claims().Decide().verdict, MotionClaims::Verdict::kWait);
  c.Tick(6.5);
  EXPECT_EQ(c.claims().Decide().verdict, MotionClaims::Verdict::kGo);
  c.OnPeerStatus("r2", 7);
  c.Tick(7.1);
  EXPECT_EQ(c.claims().Decide().verdict, MotionClaims::Verdict::kWait);
  // Its own status is not a peer's.
  c.OnPeerStatus("r1", 8);
  EXPECT_EQ(c.Report()["received"]["arm_samples"].size(), 2u);
}

// A robot of the cell whose agent never came, after the wait: not waited for.
TEST(AgentCoordinatorTest, APeerNeverHeardIsForgottenAfterTheWait) {
  AgentCoordinator c = ReadyAgent();
  c.claims().Claim({Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones())});
  c.Tick(20);
  EXPECT_EQ(c.claims().Decide().verdict, MotionClaims::Verdict::kWait);
  EXPECT_EQ(c.claims().Unheard(), (std::vector<std::string>{"r2"}));
  c.Tick(31);
  EXPECT_TRUE(c.claims().Unheard().empty());
  EXPECT_EQ(c.claims().Decide().verdict, MotionClaims::Verdict::kGo);
}

// A round the allocator started without a robot whose agent never came: that robot is
// not waited for either (its agent was not started; it would have to claim first).
TEST(AgentCoordinatorTest, APeerNeverHeardAndNotInTheRoundIsNotWaitedFor) {
  AgentCoordinator c = ReadyAgent();
  c.claims().Claim({Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones())});
  c.OnAnnouncement(kAllocator, 1, {"t1"}, {"r1", "r2"});
  EXPECT_EQ(c.claims().Decide().verdict, MotionClaims::Verdict::kWait);
  c.OnAnnouncement(kAllocator, 2, {"t1"}, {"r1"});
  EXPECT_EQ(c.claims().Decide().verdict, MotionClaims::Verdict::kGo);
  EXPECT_TRUE(c.claims().Unheard().empty());
}

// Work cells: the rounds are the cell's, so a robot of a neighbouring cell (whose arm can
// reach into this one) is never in them and keeps being waited for until the wait ends.
TEST(AgentCoordinatorTest, ARobotOfAnotherCellIsNotForgottenForMissingFromTheRound) {
  ClutterOptions o;
  o.cells = 2;
  o.objects = 2;
  const Scene scene = GenerateClutterScene(o);  // r1, r2 at cell1; r3, r4 at cell2
  AgentCoordinator c = Make("r1");
  c.Tick(0);
  SceneNews news;
  news.statics = scene;
  news.peers = {"r1", "r2", "r3", "r4"};
  c.OnScene(news, 0.1);
  c.OnAnnouncement(kAllocator, 1, {"t1"}, {"r1"});
  EXPECT_EQ(c.claims().Unheard(), (std::vector<std::string>{"r3", "r4"}));
}

TEST(AgentCoordinatorTest, TheStatusIsDueOnEveryChangeAndEverySecond) {
  AgentCoordinator c = ReadyAgent();
  EXPECT_FALSE(c.Tick(1.0).publish_status);  // nothing changed since 0.2 s
  EXPECT_TRUE(c.Tick(1.3).publish_status);   // a second since the last
  EXPECT_FALSE(c.Tick(1.5).publish_status);
  c.OnAnnouncement(kAllocator, 1, {"t1"}, {"r1"});
  EXPECT_TRUE(c.Tick(1.6).publish_status);
  EXPECT_FALSE(c.Tick(1.7).publish_status);
  EXPECT_TRUE(c.Tick(2.7).publish_status);
}

TEST(AgentCoordinatorTest, AFailureKeepsItsFirstReasonAndExitCode) {
  AgentCoordinator c = ReadyAgent();
  c.Fail("cannot read work cell 'cell1': refused", kExitUsage);
  c.Fail("later", kExitFailure);
  c.SetActivity(AgentActivity::kPlanning);  // a worker finishing late changes nothing
  const Step s = c.Tick(1);
  EXPECT_TRUE(s.done);
  EXPECT_EQ(s.exit_code, kExitUsage);
  EXPECT_EQ(c.failure(), "cannot read work cell 'cell1': refused");
  EXPECT_EQ(c.activity(), AgentActivity::kFailed);
  EXPECT_EQ(c.Report()["failure"], "cannot read work cell 'cell1': refused");
}

TEST(AgentCoordinatorTest, TheWorldGoneAndBackIsTold) {
  AgentCoordinator c = ReadyAgent();
  EXPECT_TRUE(c.world_alive());
  EXPECT_EQ(c.world_outages(), 0u);
  c.OnWorldLost(kWorldIncarnation);
  EXPECT_FALSE(c.world_alive());
  EXPECT_EQ(c.world_outages(), 1u);
  c.OnWorldStatus(9, 4.0, kWorldIncarnation + 1);  // restarted
  EXPECT_TRUE(c.world_alive());
  EXPECT_EQ(c.world_outages(), 1u);
  EXPECT_EQ(c.world_version(), 9u);
  EXPECT_DOUBLE_EQ(c.view().sim_time(), 4.0);
}

TEST(AgentCoordinatorTest, AWorldRestartedBeforeItsLossWasNoticedIsAnOutageAllTheSame) {
  AgentCoordinator c = ReadyAgent();
  c.OnWorldStatus(2, 1.0, kWorldIncarnation);  // the same world: nothing happened
  EXPECT_EQ(c.world_outages(), 0u);
  // A restarted world speaks before the dead one's lease ran out.
  c.OnWorldStatus(9, 4.0, kWorldIncarnation + 1);
  EXPECT_TRUE(c.world_alive());
  EXPECT_EQ(c.world_outages(), 1u);
  // The dead one's loss, noticed late, is not the living one's.
  c.OnWorldLost(kWorldIncarnation);
  EXPECT_TRUE(c.world_alive());
  EXPECT_EQ(c.world_outages(), 1u);
  c.OnWorldLost(kWorldIncarnation + 1);
  EXPECT_FALSE(c.world_alive());
  EXPECT_EQ(c.world_outages(), 2u);
  c.OnWorldLost(kWorldIncarnation + 1);  // told twice (two instances of one writer): one outage
  EXPECT_EQ(c.world_outages(), 2u);
}

}  // namespace
}  // namespace mrtmp::agents

namespace mrtmp::agents {
namespace {

// Two work cells of two robots each, as the world serves them: cell2 simulated with cell1.
ServedScene TwoCells() {
  ClutterOptions o;
  o.objects = 4;
  o.cells = 2;
  ServedScene s;
  s.statics = GenerateClutterScene(o);
  for (const auto& obj : s.statics.objects) s.object_ids.push_back(obj.id);
  s.statics.objects.clear();
  s.digest = "whole";
  s.fixed_digest = "whole-fixed";
  for (const auto& t : s.statics.tables) s.cells.push_back({t.id, t.id + "-digest", t.id + "-fixed", 4, {}});
  return s;
}

TEST(AgentReadsTest, OnOneTableAnAgentReadsEverything) {
  ServedScene s;
  s.statics = Clutter();
  const auto reads = ReadsFor(s, "r1", false);
  ASSERT_TRUE(reads);
  EXPECT_EQ(*reads, AgentReads{});
  EXPECT_FALSE(ReadsFor(s, "r9", false)) << "a robot the scene does not have";
}

TEST(AgentReadsTest, AroundOneTableAnAgentReadsTheArmsAndClaimsOfTheRobotsThatCanMeetIt) {
  ServedScene s;
  s.statics = Clutter();
  s.meets["r1"] = {"r1", "r2"};
  const auto reads = ReadsFor(s, "r1", false);
  ASSERT_TRUE(reads);
  EXPECT_EQ(reads->cell, "");
  EXPECT_TRUE(reads->states.empty()) << "every object";
  EXPECT_EQ(reads->arms, std::vector<std::string>{"world/reach/r1"});
  EXPECT_EQ(reads->claims, (std::vector<std::string>{"r1", "r2"}));
  EXPECT_EQ(NewsFor(s, "r1", reads).peers, (std::vector<std::string>{"r1", "r2"}));
  // Under DDS-Security every arm's states come in one partition; the claims are the same.
  EXPECT_TRUE(ReadsFor(s, "r1", true)->arms.empty());
  EXPECT_EQ(ReadsFor(s, "r1", true)->claims, reads->claims);
  // A robot the world says nothing of: everything.
  EXPECT_EQ(*ReadsFor(s, "r2", false), AgentReads{});
}

TEST(AgentReadsTest, InAWorkCellAnAgentReadsItsCellsStatesAndTheClaimsOfArmsThatCanMeetIt) {
  ServedScene s = TwoCells();
  const std::string cell1 = s.statics.tables[0].id, cell2 = s.statics.tables[1].id;
  auto reads = ReadsFor(s, "r1", false);
  ASSERT_TRUE(reads);
  EXPECT_EQ(reads->cell, cell1);
  EXPECT_EQ(reads->states, std::vector<std::string>{"world/" + cell1});
  EXPECT_EQ(reads->arms, reads->states);
  EXPECT_EQ(reads->claims, (std::vector<std::string>{"r1", "r2"}));
  // Under DDS-Security every cell's states come in one partition.
  EXPECT_TRUE(ReadsFor(s, "r1", true)->states.empty());
  EXPECT_TRUE(ReadsFor(s, "r1", true)->arms.empty());
  // A cell simulated with another: its arms can reach in, so their claims count.
  s.cells[0].simulated_with = {cell2};
  EXPECT_EQ(ReadsFor(s, "r1", false)->claims, (std::vector<std::string>{"r1", "r2", "r3", "r4"}));
  EXPECT_EQ(ReadsFor(s, "r3", false)->claims, (std::vector<std::string>{"r3", "r4"}));
}

TEST(AgentReadsTest, ASceneThatChangesWhatTheAgentReadsIsRefusedWithBothSides) {
  ServedScene s = TwoCells();
  const AgentReads was = *ReadsFor(s, "r1", false);
  EXPECT_FALSE(ReadsChange(was, *ReadsFor(s, "r1", false), "r1"));
  s.cells[0].simulated_with = {s.statics.tables[1].id};
  const auto why = ReadsChange(was, *ReadsFor(s, "r1", false), "r1");
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("claims of r1,r2,r3,r4, were r1,r2"), std::string::npos) << *why;
  EXPECT_NE(why->find("restart the agent"), std::string::npos) << *why;
  // Another cell name with the same partitions reads the same.
  AgentReads renamed = was;
  renamed.cell = "elsewhere";
  EXPECT_FALSE(ReadsChange(was, renamed, "r1"));
  // Other states' partitions alone are a change too (DDS-Security switched on, say).
  AgentReads all_states = was;
  all_states.states.clear();
  EXPECT_TRUE(ReadsChange(was, all_states, "r1"));
}

TEST(AgentReadsTest, TheNewsCarryTheCellsDigestsAndCount) {
  ServedScene s = TwoCells();
  s.first_version = 5;
  s.descriptions["r3"] = {"mrtmp://robots/none.urdf", "<not a robot", "", ""};
  const auto reads = ReadsFor(s, "r3", false);
  const SceneNews news = NewsFor(s, "r3", reads);
  const std::string cell2 = s.statics.tables[1].id;
  EXPECT_EQ(news.cell, cell2);
  EXPECT_EQ(news.digest, cell2 + "-digest");
  EXPECT_EQ(news.fixed_digest, cell2 + "-fixed");
  EXPECT_EQ(news.objects_expected, 4u);
  EXPECT_EQ(news.object_ids.size(), 8u);
  EXPECT_EQ(news.first_version, 5u);
  EXPECT_EQ(news.peers, (std::vector<std::string>{"r3", "r4"}));
  EXPECT_FALSE(news.description);
  EXPECT_FALSE(news.description_error.empty());
  // No cell of its own: the whole scene's.
  const SceneNews stranger = NewsFor(s, "r9", std::nullopt);
  EXPECT_EQ(stranger.digest, "whole");
  EXPECT_EQ(stranger.objects_expected, 8u);
}

// A mixed team: the news carry every other robot's description as the world shipped it,
// and the snapshot puts each arm's joints in the order of its own description, not of this
// robot's (a UR5e's seven entries, six joints and the gripper, not a Panda's eight).
TEST(AgentReadsTest, EachOtherArmComesWithItsOwnDescription) {
  ClutterOptions o;
  o.objects = 4;
  o.robots = 4;
  o.robot_descriptions = {"mrtmp://robots/panda.urdf", "mrtmp://robots/ur5e.urdf"};
  const Scene scene = GenerateClutterScene(o);
  ASSERT_EQ(scene.robots[1].description, "mrtmp://robots/ur5e.urdf");
  ServedScene served;
  served.statics = scene;
  for (const auto& r : scene.robots) {
    const RobotDescription d = LoadRobotDescription(r.description_path.string());
    served.descriptions[r.id] = {r.description, d.urdf_text, d.srdf_text, d.config_text};
  }
  const SceneNews news = NewsFor(served, "r1", std::nullopt);
  ASSERT_TRUE(news.description) << news.description_error;
  EXPECT_EQ(news.description->name, "panda");
  // r3, a Panda too, is of this robot's own model; r2 and r4 come with theirs.
  ASSERT_EQ(news.arms.size(), 2u);
  EXPECT_EQ(news.arms.at("r2").name, "ur5e");
  EXPECT_EQ(news.arms.at("r4").name, "ur5e");
  EXPECT_EQ(news.arms.count("r3"), 0u);
  EXPECT_EQ(news.arms.at("r2").Config().tool_frame, "gripper_tcp");

  AgentCoordinator c = Make("r1");
  c.OnScene(news, 0.1);
  const RobotModel panda(*c.description());
  ASSERT_EQ(c.arm_descriptions().size(), 2u);
  const RobotDescription& ur5e = c.arm_descriptions().at("r2");
  ArmView arm;
  for (const auto& j : ur5e.joints) arm.joint_names.push_back(j.name);
  arm.positions = {0.1, -1.2, 1.3, -0.4, 0.5, 0.6, 0.02};
  arm.version = 1;
  c.OnArm("r2", arm, 0);
  const WorldSnapshot w = c.Snapshot(panda);
  ASSERT_EQ(w.arms.at("r2").size(), 7);
  EXPECT_DOUBLE_EQ(w.arms.at("r2")[2], 1.3);
  EXPECT_DOUBLE_EQ(w.arms.at("r2")[6], 0.02);
  // A description of another robot that does not parse is this agent's failure: it could
  // not keep clear of that arm.
  served.descriptions["r2"].urdf = "<not a robot";
  EXPECT_NE(NewsFor(served, "r1", std::nullopt).description_error.find("robot r2's"),
            std::string::npos);
}

}  // namespace
}  // namespace mrtmp::agents
