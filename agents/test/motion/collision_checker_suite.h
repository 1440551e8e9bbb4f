#pragma once

// The suite every CollisionChecker that models obstacles must pass (as Drake's abstract
// collision-checker tests): instantiate it with a factory for the implementation.
//
//   INSTANTIATE_TEST_SUITE_P(Fcl, CollisionCheckerSuite, ::testing::Values(MakeFcl));

#include <functional>
#include <memory>

#include <gtest/gtest.h>

#include "mrtmp/motion/fcl_checker.h"
#include "panda.h"

namespace mrtmp::motion::test {

/// Builds the checker under test for a robot based at X_WB among `obstacles`.
using CheckerFactory = std::function<std::unique_ptr<CollisionChecker>(
    std::shared_ptr<const RobotModel>, const Pose& X_WB, const std::vector<Obstacle>& obstacles)>;

struct NamedFactory {
  std::string name;
  CheckerFactory make;
};

class CollisionCheckerSuite : public ::testing::TestWithParam<NamedFactory> {
 protected:
  std::unique_ptr<CollisionChecker> Make(const std::vector<Obstacle>& obstacles,
                                         const Pose& X_WB = Pose::Identity()) const {
    return GetParam().make(PandaModel(), X_WB, obstacles);
  }
  // The TCP at the ready pose sits at (0.3069, 0, 0.4869) in the base frame.
  static Obstacle BoxAt(const std::string& id, const Eigen::Vector3d& p, double side) {
    return {id, Shape::Box(side, side, side), MakePose(p, 0, 0, 0)};
  }
};

TEST_P(CollisionCheckerSuite, FreeSpaceIsValid) {
  const auto checker = Make({});
  EXPECT_TRUE(checker->IsStateValid(Ready()));
  EXPECT_TRUE(checker->IsStateValid(Ready(0.0))) << "closed fingers touch each other by design";
  EXPECT_TRUE(checker->Collisions(Ready()).empty());
}

TEST_P(CollisionCheckerSuite, ObstacleAroundTheHandIsACollision) {
  const auto checker = Make({BoxAt("crate", {0.31, 0, 0.50}, 0.10)});
  EXPECT_FALSE(checker->IsStateValid(Ready()));
  const auto pairs = checker->Collisions(Ready());
  ASSERT_FALSE(pairs.empty());
  bool named = false;
  for (const auto& p : pairs) named |= p.b == "crate" && p.a.rfind("panda_", 0) == 0;
  EXPECT_TRUE(named);
}

TEST_P(CollisionCheckerSuite, ObstaclesAreInTheWorldFrame) {
  // The same crate, with the robot moved 1 m away: no collision.
  const auto checker = Make({BoxAt("crate", {0.31, 0, 0.50}, 0.10)}, MakePose({1, 0, 0}, 0, 0, 0));
  EXPECT_TRUE(checker->IsStateValid(Ready()));
  const auto moved = Make({BoxAt("crate", {1.31, 0, 0.50}, 0.10)}, MakePose({1, 0, 0}, 0, 0, 0));
  EXPECT_FALSE(moved->IsStateValid(Ready()));
}

TEST_P(CollisionCheckerSuite, LimitsAndNumbers) {
  const auto checker = Make({});
  Eigen::VectorXd q = Ready();
  q[3] = 0.1;  // beyond joint 4's upper limit
  EXPECT_FALSE(checker->IsStateValid(q));
  q = Ready();
  q[0] = NAN;
  EXPECT_FALSE(checker->IsStateValid(q));
  EXPECT_FALSE(checker->IsStateValid(Eigen::VectorXd::Zero(3)));
}

TEST_P(CollisionCheckerSuite, SelfCollisionIsACollision) {
  const auto checker = Make({});
  // Elbow folded fully and the wrist bent back onto the upper arm.
  Eigen::VectorXd q = Ready();
  q[3] = -3.0;
  q[5] = 3.7;
  q[1] = 1.7;
  const auto pairs = checker->Collisions(q);
  ASSERT_FALSE(pairs.empty());
  EXPECT_FALSE(checker->IsStateValid(q));
  for (const auto& p : pairs) {
    EXPECT_EQ(p.a.rfind("panda_", 0), 0u);
    EXPECT_EQ(p.b.rfind("panda_", 0), 0u);
  }
}

TEST_P(CollisionCheckerSuite, MotionThroughAWallIsInvalid) {
  // Turning the base from -1.2 to 1.2 rad sweeps the hand (0.31 m out) through a thin
  // wall at x = 0.30 that neither end touches.
  const auto checker = Make({{"wall", Shape::Box(0.02, 0.4, 1.0), MakePose({0.30, 0, 0.5}, 0, 0, 0)}});
  Eigen::VectorXd a = Ready(), b = Ready();
  a[0] = -1.2;
  b[0] = 1.2;
  ASSERT_TRUE(checker->IsStateValid(a));
  ASSERT_TRUE(checker->IsStateValid(b));
  EXPECT_FALSE(checker->IsMotionValid(a, b, 0.01));
  EXPECT_TRUE(checker->IsMotionValid(a, a, 0.01));
}

TEST_P(CollisionCheckerSuite, ClonesAnswerTheSame) {
  const auto checker = Make({BoxAt("crate", {0.31, 0, 0.50}, 0.10)});
  const auto clone = checker->Clone();
  EXPECT_EQ(clone->IsStateValid(Ready()), checker->IsStateValid(Ready()));
  Eigen::VectorXd q = Ready();
  q[0] = 1.5;
  EXPECT_EQ(clone->IsStateValid(q), checker->IsStateValid(q));
  EXPECT_TRUE(clone->IsStateValid(q));
}

}  // namespace mrtmp::motion::test
