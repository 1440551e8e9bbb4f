// The TMP loop (AND/OR network, motion layer) of the agents driving the world's
// simulation in one process: what it picks, what it moves, and that nothing collides.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mrtmp/agents/feasibility_oracle.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/scene_generator.h"
#include "sim_port.h"

namespace mrtmp::testing {
namespace {

struct Rig {
  explicit Rig(Scene scene) : state(std::move(scene)), sim(state) {}
  world::WorldState state;
  world::Simulation sim;

  // One robot's TMP loop against the simulation.
  struct Arm {
    std::unique_ptr<agents::MotionLayer> motion;
    std::unique_ptr<SimPort> port;
    std::unique_ptr<agents::TaskRunner> runner;
  };
  Arm MakeArm(const std::string& robot, agents::TaskRunnerOptions runner_options = {},
              const agents::MotionLayerOptions& motion_options = {}) {
    const SceneRobot* r = state.scene().FindRobot(robot);
    const std::string urdf = r->description_path.string();
    auto model = std::make_shared<const RobotModel>(LoadRobotDescription(urdf));
    Arm arm;
    arm.motion = std::make_unique<agents::MotionLayer>(model, *r, agents::ArmDynamicLimits(*model),
                                                       motion_options);
    arm.port = std::make_unique<SimPort>(state, sim, robot);
    arm.runner = std::make_unique<agents::TaskRunner>(
        task::Domain::Load(DataDir() / "domains" / "clutter.yaml", agents::KnownActions()),
        *arm.motion, *arm.port, runner_options);
    return arm;
  }

  agents::TaskOutcome Pick(const std::string& robot, agents::Task task,
                           const agents::MotionLayerOptions& motion_options = {}) {
    Arm arm = MakeArm(robot, {}, motion_options);
    auto out = arm.runner->Run(task);
    for (const auto& line : out.trace) std::cout << line << "\n";
    for (const auto& c : arm.port->contacts) {
      ADD_FAILURE() << "collision " << c.body_a << " - " << c.body_b << " at " << c.time;
    }
    std::cout << fmt::format(
        "{} {}: {} {} d={} removed [{}] graph {:.3f}s search {:.4f}s motion {} in {:.2f}s exec {} "
        "sim {:.1f}s\n",
        robot, task.target, out.success ? "picked" : "failed", out.reason, out.stats.depth,
        fmt::join(out.removed, ","), out.stats.graph_s, out.stats.search_s,
        out.stats.motion_attempts, out.stats.motion_s, out.stats.executions,
        out.stats.execution_sim_s);
    return out;
  }
  ObjectStatus Status(const std::string& id) const {
    return state.objects()[state.ObjectIndex(id)].status;
  }
  Eigen::Vector2d Position(const std::string& id) const {
    return state.objects()[state.ObjectIndex(id)].object.X_WO.translation().head<2>();
  }
};

TEST(TmpSimTest, DefaultSceneBothTargets) {
  ClutterOptions o;
  o.objects = 20;
  o.seed = 1;
  Rig rig(GenerateClutterScene(o));
  const auto& targets = rig.state.scene().targets;
  ASSERT_EQ(targets.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    agents::Task t;
    t.target = targets[k];
    const auto out = rig.Pick(k == 0 ? "r1" : "r2", t);
    EXPECT_TRUE(out.success) << out.reason;
    EXPECT_EQ(rig.Status(t.target), ObjectStatus::kInSafeRegion);
  }
}

// A robot whose task is allocated elsewhere right after it grasped the target puts the
// target away; the robot the target now belongs to waits while it is in the other hand
// (here for 1 s, then it gives up), and once it is put away finds it picked.
TEST(TmpSimTest, ATargetLeftInAnotherHandIsWaitedForAndPutAway) {
  Rig rig(
      LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) / "tests/system/scenes/open_target.yaml"));
  agents::Task task;
  task.target = rig.state.scene().targets.at(0);
  Rig::Arm r1 = rig.MakeArm("r1");
  r1.port->stop_once_holding = true;
  const auto cut = r1.runner->Run(task);
  ASSERT_TRUE(cut.stopped) << cut.reason;
  ASSERT_EQ(rig.Status(task.target), ObjectStatus::kHeld);
  agents::TaskRunnerOptions impatient;
  impatient.held_elsewhere_wait = 1.0;
  Rig::Arm r2 = rig.MakeArm("r2", impatient);
  const auto waited = r2.runner->Run(task);
  EXPECT_FALSE(waited.success);
  EXPECT_EQ(waited.reason, task.target + " stayed in another arm's hand for 1 s");
  r1.port->stop_once_holding = false;
  const auto put = r1.runner->PutAway();
  ASSERT_TRUE(put.success) << put.reason;
  EXPECT_EQ(put.removed, std::vector<std::string>{task.target}) << "into a safe region";
  EXPECT_EQ(rig.Status(task.target), ObjectStatus::kInSafeRegion);
  EXPECT_TRUE(r1.runner->PutAway().success) << "an empty hand: nothing to do";
  const auto picked = r2.runner->Run(task);
  EXPECT_TRUE(picked.success) << picked.reason;
  for (const auto* arm : {&r1, &r2}) EXPECT_TRUE(arm->port->contacts.empty());
}

// A safe region with one slot: the target needs it, so the blocker in front is set aside
// on the table instead, clear of the way from the robot to the target, and the target is
// picked into the slot.
// r1 picks t1 of one_blocker.yaml with side grasps (from above, t1 would be taken without
// moving b1): b1 first, and t1 into a safe region.
agents::TaskOutcome PickT1BehindB1(Rig& rig) {
  agents::Task t;
  t.target = "t1";
  agents::MotionLayerOptions side;
  side.grasps = motion::GraspSet::kSide;
  agents::TaskOutcome out = rig.Pick("r1", t, side);
  EXPECT_TRUE(out.success) << out.reason;
  EXPECT_TRUE(!out.removed.empty() && out.removed.front() == "b1")
      << fmt::format("{}", fmt::join(out.removed, ","));
  EXPECT_EQ(rig.Status("t1"), ObjectStatus::kInSafeRegion);
  return out;
}

TEST(TmpSimTest, ABlockerGoesOnTheTableWhenNoSlotIsLeft) {
  Scene scene =
      LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) / "tests/system/scenes/one_blocker.yaml");
  scene.safe_regions.resize(1);
  scene.safe_regions[0].size_x = scene.safe_regions[0].size_y = kDefaultSafeSlotSpacing;
  ASSERT_EQ(SafeSlots(scene.safe_regions[0]).size(), 1u);
  const Eigen::Vector2d b1_before = scene.FindObject("b1")->X_WO.translation().head<2>();
  const Eigen::Vector2d t1 = scene.FindObject("t1")->X_WO.translation().head<2>();
  const Eigen::Vector2d base = scene.FindRobot("r1")->X_WB.translation().head<2>();
  Rig rig(std::move(scene));
  const auto out = PickT1BehindB1(rig);
  ASSERT_TRUE(out.success && !out.removed.empty());
  EXPECT_GT((rig.Position("b1") - b1_before).norm(), 0.15) << "b1 was moved";
  // Each on the table, off the corridor from the target to the robot's base, and away
  // from the target.
  const Eigen::Vector2d axis = (base - t1).normalized();
  for (const auto& id : out.removed) {
    ASSERT_EQ(rig.Status(id), ObjectStatus::kOnTable) << id;
    const Eigen::Vector2d v = rig.Position(id) - t1;
    const double along = std::clamp(v.dot(axis), 0.0, (base - t1).norm());
    EXPECT_GE((v - along * axis).norm(), 0.1) << id << " at " << rig.Position(id).transpose();
    EXPECT_GE(v.norm(), 0.18) << id << " at " << rig.Position(id).transpose();
  }
}

// The last slots of a robot's regions are kept for the targets it may deliver, not for
// every target on the table: with three free slots and its one target, r1 puts b1 into a
// slot although three more targets stand at the table's far end, beyond its reach (it
// would keep its slots for four targets otherwise and set b1 aside on the table).
TEST(TmpSimTest, SlotsAreKeptOnlyForTheTargetsThisRobotMayDeliver) {
  Scene scene =
      LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) / "tests/system/scenes/one_blocker.yaml");
  scene.robots.resize(1);  // r1 alone, at a longer table
  scene.tables.at(0).X_WT.translation().x() = 0.35;
  scene.tables.at(0).size_x = 1.6;
  scene.safe_regions.resize(1);
  scene.safe_regions[0].size_x = 3 * kDefaultSafeSlotSpacing;
  scene.safe_regions[0].size_y = kDefaultSafeSlotSpacing;
  ASSERT_EQ(SafeSlots(scene.safe_regions[0]).size(), 3u);
  const SceneObject proto = *scene.FindObject("t1");
  for (int i = 0; i < 3; ++i) {
    SceneObject far = proto;
    far.id = fmt::format("far{}", i);
    far.X_WO.translation().x() = 0.8 + 0.1 * i;
    far.X_WO.translation().y() = 0.3;
    scene.objects.push_back(far);
    scene.targets.push_back(far.id);
  }
  Rig rig(std::move(scene));
  const auto out = PickT1BehindB1(rig);
  ASSERT_TRUE(out.success && !out.removed.empty());
  EXPECT_EQ(rig.Status("b1"), ObjectStatus::kInSafeRegion) << "into a slot, not aside";
}

// The target can be grasped but no slot is in reach: the task fails with the reason after
// a few graphs (grasping what the hand already holds is no progress), and the target stays
// in the hand or on the table, accounted for.
TEST(TmpSimTest, ATargetWithNowhereToGoFailsInsteadOfLooping) {
  Scene scene =
      LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) / "tests/system/scenes/open_target.yaml");
  for (auto& region : scene.safe_regions) region.X_WS.translation().x() += 5.0;
  Rig rig(std::move(scene));
  agents::Task t;
  t.target = rig.state.scene().targets.at(0);
  const auto out = rig.Pick("r1", t);
  EXPECT_FALSE(out.success);
  EXPECT_NE(out.reason.find("out of reach"), std::string::npos) << out.reason;
  EXPECT_LE(out.stats.depth, 12) << out.reason;
}

// A helper clearing b1 for another robot, with its only slot taken: what it clears must
// leave the table, so b1 is not set aside there; the task fails with the reason instead of
// moving b1 about for ever.
TEST(TmpSimTest, AClearingTaskWithNoSlotLeftFails) {
  Scene scene =
      LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) / "tests/system/scenes/one_blocker.yaml");
  scene.safe_regions.resize(1);
  scene.safe_regions[0].size_x = scene.safe_regions[0].size_y = kDefaultSafeSlotSpacing;
  SceneObject filler = *scene.FindObject("w3");
  filler.id = "in_slot";
  filler.X_WO.translation().head<2>() = SafeSlots(scene.safe_regions[0]).at(0).head<2>();
  scene.objects.push_back(filler);
  Rig rig(std::move(scene));
  agents::Task t;
  t.kind = agents::Task::Kind::kClear;
  t.target = "t1";
  t.objects = {"b1"};
  const auto out = rig.Pick("r1", t);
  EXPECT_FALSE(out.success);
  EXPECT_TRUE(out.removed.empty());
  EXPECT_EQ(rig.Status("b1"), ObjectStatus::kOnTable);
  EXPECT_NE(out.reason.find("slot"), std::string::npos) << out.reason;
  // Each graph asks the same queries of an unchanged world: planned once, then cached.
  EXPECT_LE(out.stats.motion_attempts, 2);
  EXPECT_GE(out.stats.cached_queries, out.stats.depth - 1);
}

// `mrtmp run --objects 30 --seed 2 --num-targets 4`: o24 stands 0.33 m in front of r1,
// reached only at angles where the folded arm has no room to rise straight up 0.1 m with
// the hand level (its straight lift runs into itself or out of reach). The lift tries the
// other branches of the arm, up and back along the approach, and up less, each straight
// and then planned, and the target is picked.
TEST(TmpSimTest, ABlockedLiftIsTakenAnotherWay) {
  ClutterOptions o;
  o.objects = 30;
  o.seed = 2;
  o.num_targets = 4;
  Rig rig(GenerateClutterScene(o));
  const auto& targets = rig.state.scene().targets;
  ASSERT_NE(std::find(targets.begin(), targets.end(), "o24"), targets.end());
  agents::Task t;
  t.target = "o24";
  const auto out = rig.Pick("r1", t);
  EXPECT_TRUE(out.success) << out.reason;
  EXPECT_EQ(rig.Status("o24"), ObjectStatus::kInSafeRegion);
}

// Under a shelf no straight lift is free (up, up and back, up a little): the lift is
// planned, with the target in the hand, back out from under the shelf and up. Without
// planned short moves the same pick fails.
TEST(TmpSimTest, ATargetUnderAShelfIsLiftedOutOnAPlannedPath) {
  const Scene scene = LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) /
                                "tests/system/scenes/shelf_over_target.yaml");
  agents::Task t;
  t.target = "t1";
  {
    Rig rig(scene);
    const auto out = rig.Pick("r1", t);
    ASSERT_TRUE(out.success) << out.reason;
    EXPECT_EQ(rig.Status("t1"), ObjectStatus::kInSafeRegion);
  }
  agents::MotionLayerOptions straight_only;
  straight_only.short_plan_budget = 0;
  Rig rig(scene);
  const auto out = rig.Pick("r1", t, straight_only);
  EXPECT_FALSE(out.success);
  EXPECT_NE(out.reason.find("lift"), std::string::npos) << out.reason;
  EXPECT_NE(out.reason.find("slab"), std::string::npos) << out.reason;
  EXPECT_EQ(rig.Status("t1"), ObjectStatus::kOnTable);
}

// In clutter_64_seed_2, r1's first IK solution by damped least squares for o7's side
// grasp at 0.87 rad cannot make the straight approach (a joint runs into its limit;
// planned, the arm meets itself); its second branch can. The angle is taken on that
// branch, not given up for the next one. (The closed form's first branch there works.)
TEST(TmpSimTest, AGraspWhoseFirstArmBranchIsBlockedIsTakenOnAnother) {
  const Scene scene = LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) /
                                "tests/system/scenes/clutter_64_seed_2.yaml");
  Rig rig(scene);
  const auto angle = [&](int branches) {
    agents::MotionLayerOptions m;
    m.ik_branches = branches;
    m.ik.closed_form = false;
    Rig::Arm arm = rig.MakeArm("r1", {}, m);
    const agents::QueryResult q = arm.motion->PlanPick(arm.port->Sense(), "o7");
    EXPECT_EQ(q.status, agents::QueryStatus::kPlanned) << q.detail;
    EXPECT_EQ(q.family, motion::GraspFamily::kSide);
    return q.angle;
  };
  EXPECT_NEAR(angle(3), 0.87, 0.01);
  EXPECT_GT(std::abs(angle(1) - 0.87), 0.05);  // one branch: the angle is lost
  agents::Task t;
  t.target = "o7";
  const auto out = rig.Pick("r1", t);
  ASSERT_TRUE(out.success) << out.reason;
  EXPECT_TRUE(out.removed.empty());
}

// The target of one_blocker walled in at its sides and back, a can in front: side grasps
// must move the can first; from above the fingers fit between the walls, and the target
// is taken with nothing moved. --grasps side keeps the paper's behaviour.
TEST(TmpSimTest, ATargetWalledInAtItsSidesIsTakenFromAbove) {
  const Scene scene =
      LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) / "tests/system/scenes/one_blocker.yaml");
  agents::Task t;
  t.target = "t1";
  {
    Rig rig(scene);
    const auto out = rig.Pick("r1", t);
    ASSERT_TRUE(out.success) << out.reason;
    EXPECT_TRUE(out.removed.empty()) << fmt::format("{}", fmt::join(out.removed, ","));
    EXPECT_EQ(out.stats.top_grasps, 1);
    EXPECT_EQ(rig.Status("t1"), ObjectStatus::kInSafeRegion);
  }
  agents::MotionLayerOptions side;
  side.grasps = motion::GraspSet::kSide;
  Rig rig(scene);
  const auto out = rig.Pick("r1", t, side);
  ASSERT_TRUE(out.success) << out.reason;
  EXPECT_FALSE(out.removed.empty());
  EXPECT_EQ(out.stats.top_grasps, 0);
}

// A can knocked over in the simulation (it starts leaning and falls) lies on its side:
// no side grasp takes it, a grasp from above across its diameter does, and it is stood
// up in a safe region. A box on its side likewise.
TEST(TmpSimTest, ObjectsKnockedOverArePickedLyingAndStoodUp) {
  Scene scene =
      LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) / "tests/system/scenes/open_target.yaml");
  SceneObject can;
  can.id = "fallen";
  can.shape = Shape::Cylinder(0.03, 0.12);
  can.mass = 0.2;
  can.X_WO = MakePose({-0.12, 0.1, 0.83}, 0.6, 0, 0);  // leaning: it falls over
  SceneObject box;
  box.id = "box";
  box.shape = Shape::Box(0.05, 0.05, 0.12);
  box.mass = 0.2;
  box.X_WO = MakePose({-0.1, -0.15, 0.775}, M_PI / 2, 0, 0.3);  // on its side
  scene.objects.push_back(can);
  scene.objects.push_back(box);
  scene.targets = {"fallen", "box"};
  Rig rig(std::move(scene));
  world::SimEvents events;
  rig.sim.AdvanceTo(3.0, events);
  const auto tilt = [&](const std::string& id) {
    return AxisTiltOf(rig.state.objects()[rig.state.ObjectIndex(id)].object.X_WO.rotation());
  };
  ASSERT_GT(tilt("fallen"), 1.3) << "the simulation knocked it over";
  ASSERT_EQ(rig.Status("fallen"), ObjectStatus::kOnTable);
  Rig::Arm r1 = rig.MakeArm("r1");
  for (const std::string id : {"fallen", "box"}) {
    agents::Task t;
    t.target = id;
    const auto out = r1.runner->Run(t);
    ASSERT_TRUE(out.success) << id << ": " << out.reason;
    EXPECT_EQ(out.stats.lying_grasps, 1) << id;
    EXPECT_EQ(rig.Status(id), ObjectStatus::kInSafeRegion) << id;
    EXPECT_LT(tilt(id), 0.1) << id << " stands in its slot";
  }
  for (const auto& c : r1.port->contacts)
    ADD_FAILURE() << "collision " << c.body_a << " - " << c.body_b << " at " << c.time;
}

// A target in a ring of boxes too wide for the hand every way: each box blocks it, none
// can be grasped, and nothing else is in the way. The task fails at once with that
// verdict, naming the objects and why they cannot be moved, and nothing moves.
TEST(TmpSimTest, ATargetWhoseBlockersCannotBeMovedFailsSayingSo) {
  Scene scene =
      LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) / "tests/system/scenes/open_target.yaml");
  const Eigen::Vector3d centre = scene.FindObject("t1")->X_WO.translation();
  for (int k = 0; k < 6; ++k) {
    const double a = 2 * M_PI * k / 6;
    SceneObject box;
    box.id = fmt::format("wide{}", k);
    box.shape = Shape::Box(0.09, 0.09, 0.12);
    box.mass = 0.4;
    box.X_WO = MakePose(centre + 0.098 * Eigen::Vector3d(std::cos(a), std::sin(a), 0), 0, 0, a);
    scene.objects.push_back(box);
  }
  Rig rig(std::move(scene));
  agents::Task t;
  t.target = "t1";
  const auto out = rig.Pick("r1", t);
  EXPECT_FALSE(out.success);
  EXPECT_EQ(out.reason.rfind("no movable object would change the outcome: none of the", 0), 0u)
      << out.reason;
  EXPECT_NE(out.reason.find("wide0"), std::string::npos) << out.reason;
  EXPECT_NE(out.reason.find("wide across the fingers"), std::string::npos) << out.reason;
  EXPECT_LE(out.stats.depth, 3);
  EXPECT_EQ(out.stats.executions, 0);
  EXPECT_EQ(rig.Status("t1"), ObjectStatus::kOnTable);
}

// `robot` picks `target` of tests/system/scenes/`scene` into a safe region, no collision.
void ExpectPicked(const std::string& scene, const std::string& robot, const std::string& target) {
  Rig rig(LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) / "tests/system/scenes" / scene));
  agents::Task t;
  t.target = target;
  const auto out = rig.Pick(robot, t);
  EXPECT_TRUE(out.success) << out.reason;
  EXPECT_EQ(rig.Status(target), ObjectStatus::kInSafeRegion);
}

// The clutter bench's layout of 32 objects, seed 4: c11 stands between r1 and c21, 2.7 cm
// from it; at the normal 5 mm padding every grasp of either touches the other, and the
// task gave up. Picks fall back to the fine padding (3 mm, still continuous under the
// 2 mm re-check) and what blocks is judged at it: c11 and the others are moved, and c21
// is picked, with no collision.
TEST(TmpSimTest, ObjectsMillimetresApartArePickedAtTheFinePadding) {
  ExpectPicked("clutter_32_seed_4.yaml", "r1", "c21");
}

// The clutter bench's layout of 48 objects, seed 2: once c14 is moved, the one grasp of
// c26 that touches no object has a straight approach that runs r1's hand into its own
// first link. A grasp counts as free only when its approach line is; so c2, in the way of
// another grasp, is moved next and c26 is picked (the task had ended with "nothing blocks
// c26").
TEST(TmpSimTest, AGraspWhoseApproachTheArmCannotMakeIsNotFree) {
  ExpectPicked("clutter_48_seed_2.yaml", "r1", "c26");
}

// The arm passes the waypoints of its motions without stopping (corners rounded and the
// rounded motion re-checked): the same pick takes at least a fifth less simulated time
// than stopping at every waypoint, and nothing collides.
TEST(TmpSimTest, TheArmPassesItsWaypointsWithoutStopping) {
  double sim[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    agents::MotionLayerOptions o;
    if (k == 1) o.corner_deviation = 0;
    Rig rig(LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) / "tests/system/scenes/open_target.yaml"));
    agents::Task t;
    t.target = "t1";
    const auto out = rig.Pick("r1", t, o);
    ASSERT_TRUE(out.success) << out.reason;
    EXPECT_EQ(rig.Status("t1"), ObjectStatus::kInSafeRegion);
    sim[k] = out.stats.execution_sim_s;
  }
  EXPECT_LT(sim[0], 0.8 * sim[1]) << "through the waypoints " << sim[0] << " s, stopping " << sim[1]
                                  << " s";
}

// Every query of the TMP loop on the sphere checker (MotionLayerOptions::checker): the
// scenes where blockers are millimetres from the fingers are picked too, and the
// simulation, judging with its own geometry, sees no collision.
TEST(TmpSimTest, TheSphereCheckerAnswersEveryQuery) {
  agents::MotionLayerOptions spheres;
  spheres.checker = "spheres";
  for (const auto& [scene, target] : std::vector<std::pair<std::string, std::string>>{
           {"clutter_48_seed_2.yaml", "c26"}, {"open_target.yaml", "t1"}}) {
    Rig rig(LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) / "tests/system/scenes" / scene));
    agents::Task t;
    t.target = target;
    const auto out = rig.Pick("r1", t, spheres);
    EXPECT_TRUE(out.success) << scene << ": " << out.reason;
    EXPECT_EQ(rig.Status(target), ObjectStatus::kInSafeRegion) << scene;
  }
  spheres.checker = "gjk";
  Rig rig(LoadScene(std::filesystem::path(MRTMP_SOURCE_DIR) / "tests/system/scenes/open_target.yaml"));
  EXPECT_THROW(rig.MakeArm("r1", {}, spheres), ConfigError);
}


}  // namespace
}  // namespace mrtmp::testing
