#include "mrtmp/motion/fcl_checker.h"

#include <gtest/gtest.h>

#include "panda.h"
#include "mrtmp/common/scene_generator.h"

namespace mrtmp::motion::test {
namespace {

TEST(FclCheckerTest, DefaultAllowedCollisionsAreAdjacentLinksAndFingers) {
  const auto model = PandaModel();
  const AllowedCollisions allowed = AllowedCollisions::Default(*model);
  const auto idx = [&](const char* n) { return model->LinkIndex(n); };
  EXPECT_TRUE(allowed.Allowed(idx("panda_link0"), idx("panda_link1")));
  EXPECT_TRUE(allowed.Allowed(idx("panda_link7"), idx("panda_hand")))
      << "through link8, which has no geometry";
  EXPECT_TRUE(allowed.Allowed(idx("panda_leftfinger"), idx("panda_rightfinger")));
  EXPECT_TRUE(allowed.Allowed(idx("panda_hand"), idx("panda_leftfinger")));
  EXPECT_FALSE(allowed.Allowed(idx("panda_link1"), idx("panda_hand")));
  EXPECT_FALSE(allowed.Allowed(idx("panda_link0"), idx("panda_link7")));
}

// The pairs the robot's SRDF disables join the computed set; without an SRDF only the
// computed pairs are allowed.
TEST(FclCheckerTest, TheSrdfsDisabledPairsJoinTheAllowedSet) {
  RobotDescription d = PandaModel()->description();
  ASSERT_TRUE(d.srdf.has_value());
  d.srdf->disabled.push_back({"panda_link0", "panda_link7", "Never"});
  const auto with = std::make_shared<const RobotModel>(d);
  d.srdf.reset();
  const auto without = std::make_shared<const RobotModel>(d);
  const int l0 = with->LinkIndex("panda_link0"), l7 = with->LinkIndex("panda_link7");
  EXPECT_TRUE(AllowedCollisions::Default(*with).Allowed(l0, l7));
  EXPECT_FALSE(AllowedCollisions::Default(*without).Allowed(l0, l7));
  EXPECT_EQ(AllowedCollisions::Default(*with).size(),
            AllowedCollisions::Default(*without).size() + 1);
  // The Panda's own SRDF lists only pairs the checkers find anyway: its results stand.
  EXPECT_EQ(AllowedCollisions::Default(*PandaModel()).size(),
            AllowedCollisions::Default(*without).size());
  // A state where link 7 is folded onto the base: a collision unless the SRDF allows it.
  bool found = false;
  SeededRandom rng(3);
  for (int s = 0; s < 20000 && !found; ++s) {
    Eigen::VectorXd q(with->num_q());
    for (int i = 0; i < q.size(); ++i) q[i] = rng.Uniform(with->lower()[i], with->upper()[i]);
    for (const auto& c : FclChecker(without, Pose::Identity(), {}).Collisions(q)) {
      if ((c.a == "panda_link0" && c.b == "panda_link7") ||
          (c.a == "panda_link7" && c.b == "panda_link0")) {
        found = true;
        for (const auto& k : FclChecker(with, Pose::Identity(), {}).Collisions(q))
          EXPECT_FALSE(k.a == "panda_link0" && k.b == "panda_link7") << "allowed by the SRDF";
      }
    }
  }
  EXPECT_TRUE(found) << "no state folds link 7 onto the base";
}

TEST(FclCheckerTest, PaddingGrowsTheRobot) {
  // A box 2 cm in front of the hand's fingertips: clear without padding, hit with 3 cm.
  const Eigen::VectorXd q = Ready();
  const auto model = PandaModel();
  const Pose tcp = model->LinkPose(q, model->LinkIndex("panda_hand_tcp"));
  const Obstacle below{"plate", Shape::Box(0.3, 0.3, 0.01),
                       MakePose(tcp.translation() - Eigen::Vector3d(0, 0, 0.03), 0, 0, 0)};
  EXPECT_TRUE(FclChecker(model, Pose::Identity(), {below}).IsStateValid(q));
  FclCheckerOptions padded;
  padded.padding = 0.03;
  EXPECT_FALSE(FclChecker(model, Pose::Identity(), {below}, padded).IsStateValid(q));
}

TEST(FclCheckerTest, HeldObjectMovesWithTheHand) {
  const auto model = PandaModel();
  const Eigen::VectorXd q = Ready();
  const Pose tcp = model->LinkPose(q, model->LinkIndex("panda_hand_tcp"));
  // A shelf just below the empty hand: clear. With a can held under the hand: hit.
  // The can (12 cm) hangs from 4 cm above to 8 cm below the TCP; the fingertips end 1 cm
  // below it. A shelf whose top is 7.5 cm below the TCP.
  const Obstacle shelf{"shelf", Shape::Box(0.4, 0.4, 0.02),
                       MakePose(tcp.translation() - Eigen::Vector3d(0, 0, 0.085), 0, 0, 0)};
  FclChecker checker(model, Pose::Identity(), {shelf});
  EXPECT_TRUE(checker.IsStateValid(q));
  checker.Attach("can", Shape::Cylinder(0.03, 0.12), "panda_hand_tcp",
                 MakePose({0, 0, 0.02}, 0, 0, 0),
                 {"panda_hand", "panda_leftfinger", "panda_rightfinger"});
  EXPECT_FALSE(checker.IsStateValid(q));
  bool can_hits_shelf = false;
  for (const auto& p : checker.Collisions(q)) can_hits_shelf |= p.a == "can" && p.b == "shelf";
  EXPECT_TRUE(can_hits_shelf);
  checker.Detach("can");
  EXPECT_TRUE(checker.IsStateValid(q));
}

TEST(FclCheckerTest, OtherArmIsAnObstacle) {
  const auto model = PandaModel();
  FclChecker checker(model, Pose::Identity(), {});
  Eigen::VectorXd q = Ready();
  EXPECT_TRUE(checker.IsStateValid(q));
  // A second Panda 0.5 m away, facing this one: both ready poses reach into each other.
  checker.AddRobotObstacle("r2", *model, MakePose({0.5, 0, 0}, 0, 0, M_PI), Ready());
  EXPECT_FALSE(checker.IsStateValid(q));
  bool arm = false;
  for (const auto& p : checker.Collisions(q)) arm |= p.b.rfind("r2/panda_", 0) == 0;
  EXPECT_TRUE(arm);
  // Obstacles can be replaced without losing the other arm.
  checker.SetObstacles({});
  EXPECT_FALSE(checker.IsStateValid(q));
}

TEST(FclCheckerTest, SceneObstaclesIncludeTheTable) {
  const Scene scene = GenerateClutterScene({});
  const auto obstacles = SceneObstacles(scene);
  ASSERT_EQ(obstacles.size(), scene.objects.size() + 1);
  EXPECT_EQ(obstacles[0].id, "table");
  // Its top face is the table's top.
  EXPECT_NEAR(HighestPoint(obstacles[0].shape, obstacles[0].X_WO),
              scene.tables[0].X_WT.translation().z(), 1e-12);
  // The robot at its base on the table: its ready pose clears the table, a hand pushed
  // down into the table does not.
  const auto model = PandaModel();
  FclChecker checker(model, scene.robots[0].X_WB, {obstacles[0]});
  EXPECT_TRUE(checker.IsStateValid(Ready()));
  Eigen::VectorXd low = Ready();
  low[1] = 1.6;  // shoulder forward and down, arm nearly straight
  low[3] = -0.3;
  ASSERT_LT((scene.robots[0].X_WB * model->LinkPose(low, model->LinkIndex("panda_hand_tcp")))
                .translation()
                .z(),
            scene.tables[0].X_WT.translation().z() - 0.02)
      << "the hand is below the table top";
  EXPECT_FALSE(checker.IsStateValid(low));
}

}  // namespace
}  // namespace mrtmp::motion::test

namespace mrtmp::motion::test {
namespace {

TEST(FclCheckerTest, PlacedPrimitivesFollowTheModelsKinematics) {
  const auto model = PandaModel();
  const Pose X_WB = MakePose({0.3, -0.2, 0.75}, 0, 0, 0.7);
  FclChecker checker(model, X_WB, {});
  SeededRandom rng(2);
  for (int t = 0; t < 20; ++t) {
    Eigen::VectorXd q(8);
    for (int i = 0; i < 8; ++i) q[i] = rng.Uniform(model->lower()[i], model->upper()[i]);
    std::vector<Pose> X_BL;
    model->ForwardKinematics(q, X_BL);
    for (const auto& [name, X_WP] : checker.PlacedPrimitives(q)) {
      const int l = model->LinkIndex(name);
      ASSERT_GE(l, 0) << name;
      bool matched = false;
      for (const auto& g : model->links()[l].collisions)
        matched |= (X_WB * X_BL[l] * g.X_LG).isApprox(X_WP, 1e-9);
      EXPECT_TRUE(matched) << name;
    }
  }
}

TEST(FclCheckerTest, HeldObjectsGrowTheMotionRadii) {
  const auto model = PandaModel();
  FclChecker checker(model, Pose::Identity(), {});
  const Eigen::VectorXd before = checker.MotionRadii();
  EXPECT_TRUE(before.isApprox(model->MotionRadii()));
  // A long bar held 40 cm out from the TCP.
  checker.Attach("bar", Shape::Box(0.02, 0.02, 0.4), "panda_hand_tcp",
                 MakePose({0, 0, 0.3}, 0, 0, 0),
                 {"panda_hand", "panda_leftfinger", "panda_rightfinger"});
  const Eigen::VectorXd after = checker.MotionRadii();
  for (int i = 0; i < 7; ++i) EXPECT_GT(after[i], before[i] + 0.1) << "joint " << i;
}

TEST(FclCheckerTest, PaddedCheckerAllowsWhatTouchesWithinThePadding) {
  const auto model = PandaModel();
  FclCheckerOptions padded;
  padded.padding = 0.02;
  EXPECT_TRUE(FclChecker(model, Pose::Identity(), {}, padded).IsStateValid(Ready()));
  EXPECT_GE(AllowedCollisions::Default(*model, 0.02).size(),
            AllowedCollisions::Default(*model).size());
}

TEST(FclCheckerTest, ReAddingAnArmMovesIt) {
  const auto model = PandaModel();
  FclChecker checker(model, Pose::Identity(), {});
  checker.AddRobotObstacle("r2", *model, MakePose({0.5, 0, 0}, 0, 0, M_PI), Ready());
  EXPECT_FALSE(checker.IsStateValid(Ready()));
  checker.AddRobotObstacle("r2", *model, MakePose({3.0, 0, 0}, 0, 0, M_PI), Ready());
  EXPECT_TRUE(checker.IsStateValid(Ready())) << "the old pose is gone";
}

}  // namespace
}  // namespace mrtmp::motion::test
