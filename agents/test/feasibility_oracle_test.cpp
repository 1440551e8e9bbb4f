#include "mrtmp/agents/feasibility_oracle.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "mrtmp/common/error.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/scene_generator.h"
#include "test_objects.h"

namespace mrtmp::agents {
namespace {

using test::Can;

Scene Example() { return LoadScene(DataDir() / "scenes" / "two_pandas_example.yaml"); }

// A target in front of r1 inside a tight ring of cans: every grasp touches the ring.
Scene Ringed() {
  Scene scene = Example();
  scene.objects = {Can("t", -0.1, 0.0)};
  for (int k = 0; k < 8; ++k) {
    const double a = 2 * M_PI * k / 8;
    scene.objects.push_back(
        Can("ring" + std::to_string(k), -0.1 + 0.075 * std::cos(a), 0.075 * std::sin(a)));
  }
  scene.targets = {"t"};
  return scene;
}

WorldSnapshot AsItIs(const Scene& scene) {
  WorldSnapshot w;
  w.scene = scene;
  for (const auto& o : scene.objects) w.status[o.id] = ObjectStatus::kOnTable;
  for (const auto& r : scene.robots) {
    Eigen::VectorXd q(static_cast<Eigen::Index>(r.initial_joints.size()));
    for (std::size_t j = 0; j < r.initial_joints.size(); ++j) q[j] = r.initial_joints[j];
    w.arms[r.id] = q;
  }
  return w;
}

// The clutter does not decide the verdict: with the ring in place no grasp is free, with
// the ring removed (as the oracle removes it) r1 picks the target and delivers it.
TEST(FeasibilityOracleTest, ClutterIsRemovedAndThePickAndTheDeliveryArePlanned) {
  const Scene scene = Ringed();
  FeasibilityOracle oracle(scene);
  const ReachVerdict v = oracle.Check("r1", "t");
  EXPECT_TRUE(v.feasible) << v.reason;
  EXPECT_FALSE(v.slot.empty());
  EXPECT_GT(v.plans, 0);
  const TargetReach t = oracle.CheckTarget("t");
  EXPECT_TRUE(t.feasible);
  ASSERT_EQ(t.robots.size(), 2u);
  EXPECT_EQ(t.robots[0].robot, "r1");
  EXPECT_TRUE(t.reason.empty());
  // The same target among the ring, as an agent sees the world: blocked.
  const SceneRobot& r1 = *scene.FindRobot("r1");
  const std::string urdf = r1.description_path.string();
  auto model = std::make_shared<const RobotModel>(LoadRobotDescription(urdf));
  MotionLayer layer(model, r1, ArmDynamicLimits(*model));
  const QueryResult in_clutter = layer.PlanPick(AsItIs(scene), "t");
  EXPECT_EQ(in_clutter.status, QueryStatus::kBlocked) << in_clutter.detail;
}

// The generator promises every target within some robot's reach (ClutterOptions: targets
// drawn among the objects within reach). The oracle, the agents' own motion layer with
// every other object removed, holds it to that around one table for R = 2 to 32 robots, as
// mrtmp-bench-scale draws them (3 objects per robot, R/2 targets), at seeds nothing was
// tuned on. Under the sanitizers (47 s for R = 2 to 8), R = 2 and 4 at one seed.
TEST(FeasibilityOracleTest, EveryGeneratedTargetIsReachableBySomeRobot) {
  const std::vector<int> counts =
      MRTMP_TEST_SANITIZED ? std::vector<int>{2, 4} : std::vector<int>{2, 4, 8, 16, 32};
  for (const int robots : counts) {
    // Two seeds, one at R = 32 (its 16 targets take most of the time) and sanitized.
    for (const std::uint64_t seed : {1013u, 2029u}) {
      if ((robots == 32 || MRTMP_TEST_SANITIZED) && seed != 1013u) continue;
      ClutterOptions o;
      o.robots = robots;
      o.objects = 3 * robots;
      o.num_targets = std::max(1, robots / 2);
      o.seed = seed;
      const Scene scene = GenerateClutterScene(o);
      FeasibilityOracle oracle(scene);
      for (const TargetReach& t : oracle.CheckTargets()) {
        EXPECT_TRUE(t.feasible) << "R = " << robots << ", seed " << seed << ": " << t.target << ": "
                                << t.reason;
      }
    }
  }
}

// Out of every arm's reach: infeasible, and the reason says the pick fails.
TEST(FeasibilityOracleTest, ATargetNoArmReachesIsInfeasibleWithTheReason) {
  Scene scene = Example();
  scene.robots.erase(scene.robots.begin() + 1);  // r1 alone
  scene.objects = {Can("t", 0.42, 0.45), Can("near", -0.1, 0.0)};
  scene.targets = {"t", "near"};
  FeasibilityOracle oracle(scene);
  const auto all = oracle.CheckTargets();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_FALSE(all[0].feasible);
  EXPECT_EQ(all[0].reason.rfind("r1: pick: ", 0), 0u) << all[0].reason;
  EXPECT_TRUE(all[1].feasible) << all[1].reason;
  EXPECT_FALSE(oracle.Check("r9", "t").feasible);
  EXPECT_NE(oracle.Check("r1", "nope").reason.find("no object 'nope'"), std::string::npos);
}

// Picked is not enough: with no safe region to deliver to, the place fails.
TEST(FeasibilityOracleTest, ATargetWithNowhereToGoIsInfeasible) {
  Scene scene = Example();
  scene.safe_regions.clear();
  scene.objects = {Can("t", -0.1, 0.0)};
  scene.targets = {"t"};
  FeasibilityOracle oracle(scene);
  const ReachVerdict v = oracle.Check("r1", "t");
  EXPECT_FALSE(v.feasible);
  EXPECT_EQ(v.reason.rfind("place: ", 0), 0u) << v.reason;
}

// Objects set down in a safe region stay there: a grasp they block is blocked for good.
// Such a grasp is not free (the clearing walk would otherwise stop at a target that
// nothing on the table blocks), and the pick names the objects and why they stay.
TEST(MotionLayerTest, AGraspBlockedOnlyByObjectsThatMayNotBeMovedNamesThem) {
  const Scene scene = Ringed();
  const SceneRobot& r1 = *scene.FindRobot("r1");
  const std::string urdf = r1.description_path.string();
  auto model = std::make_shared<const RobotModel>(LoadRobotDescription(urdf));
  MotionLayer layer(model, r1, ArmDynamicLimits(*model));
  WorldSnapshot w = AsItIs(scene);
  const GraspObstruction on_table = layer.GraspBlockers(w, "t");
  EXPECT_FALSE(on_table.movable.empty());
  EXPECT_TRUE(on_table.unmovable.empty());
  for (const auto& o : scene.objects)
    if (o.id != "t") w.status[o.id] = ObjectStatus::kInSafeRegion;
  const GraspObstruction aside = layer.GraspBlockers(w, "t");
  EXPECT_TRUE(aside.movable.empty());
  ASSERT_FALSE(aside.unmovable.empty());
  EXPECT_EQ(aside.unmovable[0].rfind("ring", 0), 0u) << aside.unmovable[0];
  EXPECT_NE(aside.unmovable[0].find("(in_safe_region)"), std::string::npos);
  const QueryResult pick = layer.PlanPick(w, "t");
  EXPECT_EQ(pick.status, QueryStatus::kInfeasible);
  EXPECT_NE(pick.detail.find("touch objects that may not be moved: ring"), std::string::npos)
      << pick.detail;
}

// What the hand can do comes from its robot YAML: the tool frame and palm, the widest
// opening, the grasp families. Options naming a tool frame of their own keep it.
TEST(MotionLayerTest, TheToolFrameOpeningAndGraspFamiliesComeFromTheRobotYaml) {
  const Scene scene = Example();
  const SceneRobot& r1 = *scene.FindRobot("r1");
  const RobotDescription panda = LoadRobotDescription(r1.description_path.string());
  const SceneObject can = Can("c", -0.1, 0.0);  // 6 cm across, upright
  const auto families = [](const MotionLayer& layer, const SceneObject& o) {
    std::set<motion::GraspFamily> out;
    for (const auto& g : layer.Grasps(o).grasps) out.insert(g.family);
    return out;
  };
  {
    auto model = std::make_shared<const RobotModel>(panda);
    MotionLayer layer(model, r1, ArmDynamicLimits(*model));
    EXPECT_EQ(layer.options().tool_link, "panda_hand_tcp");
    EXPECT_EQ(layer.options().hand_link, "panda_hand");
    EXPECT_DOUBLE_EQ(layer.options().grasp.max_opening, 0.08);
    EXPECT_EQ(families(layer, can), (std::set<motion::GraspFamily>{motion::GraspFamily::kSide,
                                                                   motion::GraspFamily::kTop}));
  }
  {
    RobotDescription side_only = panda;
    side_only.config->grasp_families = {"side"};
    side_only.config->tool_frame = "panda_link8";
    auto model = std::make_shared<const RobotModel>(side_only);
    MotionLayerOptions named;
    named.tool_link = "panda_hand_tcp";
    MotionLayer layer(model, r1, ArmDynamicLimits(*model), named);
    EXPECT_EQ(layer.options().tool_link, "panda_hand_tcp");
    EXPECT_EQ(families(layer, can), std::set<motion::GraspFamily>{motion::GraspFamily::kSide});
  }
  {
    RobotDescription narrow = panda;
    narrow.config->open_width = 0.05;
    auto model = std::make_shared<const RobotModel>(narrow);
    MotionLayer layer(model, r1, ArmDynamicLimits(*model));
    const auto none = layer.Grasps(can);
    EXPECT_TRUE(none.grasps.empty());
    EXPECT_NE(none.why_none.find("wide"), std::string::npos) << none.why_none;
  }
  {
    RobotDescription bare = panda;
    bare.config.reset();
    auto model = std::make_shared<const RobotModel>(bare);
    EXPECT_THROW(ArmDynamicLimits(*model), ConfigError);
    EXPECT_THROW(MotionLayer(model, r1, {model->velocity(), {}}), ConfigError);
  }
}

// The motion layer's query cache: an identical query against an unchanged world is
// answered without planning, with the same answer; a world changed by more than the
// quantisation (0.1 mm) is planned anew.
TEST(MotionLayerTest, AnIdenticalQueryAgainstAnUnchangedWorldIsAnsweredFromTheCache) {
  Scene scene = Ringed();
  const SceneRobot& r1 = *scene.FindRobot("r1");
  const std::string urdf = r1.description_path.string();
  auto model = std::make_shared<const RobotModel>(LoadRobotDescription(urdf));
  MotionLayer layer(model, r1, ArmDynamicLimits(*model));
  WorldSnapshot w = AsItIs(scene);
  const QueryResult first = layer.PlanPick(w, "t");
  ASSERT_FALSE(first.cached);
  EXPECT_GT(first.planning_s, 0);
  const QueryResult again = layer.PlanPick(w, "t");
  EXPECT_TRUE(again.cached);
  EXPECT_EQ(again.plans, 0);
  EXPECT_EQ(again.status, first.status);
  EXPECT_EQ(again.detail, first.detail);
  EXPECT_EQ(again.blockers, first.blockers);
  const int hits = layer.cache_hits();
  EXPECT_GE(hits, 1);
  // Sensed again with a jitter below the quantisation: the same world.
  w.scene.objects[1].X_WO.translation().x() += 2e-5;
  w.sim_time += 1;
  EXPECT_TRUE(layer.PlanPick(w, "t").cached);
  // A ring can moved away by 5 cm: a new world, planned.
  w.scene.objects[1].X_WO.translation().x() -= 0.05;
  const QueryResult moved = layer.PlanPick(w, "t");
  EXPECT_FALSE(moved.cached);
  EXPECT_GT(moved.planning_s, 0);
  // Other arms count too.
  w.arms["r2"][0] += 0.3;
  EXPECT_FALSE(layer.PlanPick(w, "t").cached);
}

}  // namespace
}  // namespace mrtmp::agents
