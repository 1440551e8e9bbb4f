#pragma once

// The suite every CollisionChecker that models obstacles must pass (as Drake's abstract
// collision-checker tests), for every robot model of deploy/robots: instantiate it with
// the cases of a factory for the implementation and each model.
//
//   INSTANTIATE_TEST_SUITE_P(Fcl, CollisionCheckerSuite, ::testing::Values(SuiteCase{"x", kFcl}));

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>

#include <gtest/gtest.h>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/scene_generator.h"
#include "mrtmp/motion/fcl_checker.h"

namespace mrtmp::motion::test {

/// Builds the checker under test for a robot based at X_WB among `obstacles`.
using CheckerFactory = std::function<std::unique_ptr<CollisionChecker>(
    std::shared_ptr<const RobotModel>, const Pose& X_WB, const std::vector<Obstacle>& obstacles)>;

struct NamedFactory {
  std::string name;
  CheckerFactory make;
};

/// One robot model of deploy/robots (by name: robots/<name>.urdf) and one implementation:
/// every model gets the same suite.
struct SuiteCase {
  std::string robot;
  NamedFactory factory;
};

/// The robot models of deploy/robots, by name.
inline std::vector<std::string> RobotModelNames() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(DataDir() / "robots"))
    if (e.path().extension() == ".urdf") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

inline std::shared_ptr<const RobotModel> ModelNamed(const std::string& name) {
  static std::map<std::string, std::shared_ptr<const RobotModel>> cache;
  auto& m = cache[name];
  if (!m)
    m = std::make_shared<const RobotModel>(
        LoadRobotDescription(ResolveDataUri("mrtmp://robots/" + name + ".urdf", {}).string()));
  return m;
}

class CollisionCheckerSuite : public ::testing::TestWithParam<SuiteCase> {
 protected:
  std::shared_ptr<const RobotModel> Model() const { return ModelNamed(GetParam().robot); }
  std::unique_ptr<CollisionChecker> Make(const std::vector<Obstacle>& obstacles,
                                         const Pose& X_WB = Pose::Identity()) const {
    return GetParam().factory.make(Model(), X_WB, obstacles);
  }
  /// The robot YAML's ready pose; `closed`: the gripper closed.
  Eigen::VectorXd Ready(bool closed = false) const {
    const RobotConfig& c = Model()->description().Config();
    Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(c.ready.data(), Model()->num_q());
    if (closed)
      for (const auto& j : c.gripper_joints) q[Model()->description().JointIndex(j)] = 0.0;
    return q;
  }
  /// Where the tool frame sits at the ready pose, in the base frame.
  Eigen::Vector3d Tcp() const {
    return Model()
        ->LinkPose(Ready(), Model()->LinkIndex(Model()->description().Config().tool_frame))
        .translation();
  }
  bool IsLink(const std::string& name) const { return Model()->LinkIndex(name) >= 0; }
  static Obstacle BoxAt(const std::string& id, const Eigen::Vector3d& p, double side) {
    return {id, Shape::Box(side, side, side), MakePose(p, 0, 0, 0)};
  }
};

TEST_P(CollisionCheckerSuite, FreeSpaceIsValid) {
  const auto checker = Make({});
  EXPECT_TRUE(checker->IsStateValid(Ready()));
  EXPECT_TRUE(checker->IsStateValid(Ready(true))) << "closed fingers touch each other by design";
  EXPECT_TRUE(checker->Collisions(Ready()).empty());
}

TEST_P(CollisionCheckerSuite, ObstacleAroundTheHandIsACollision) {
  const auto checker = Make({BoxAt("crate", Tcp(), 0.10)});
  EXPECT_FALSE(checker->IsStateValid(Ready()));
  const auto pairs = checker->Collisions(Ready());
  ASSERT_FALSE(pairs.empty());
  bool named = false;
  for (const auto& p : pairs) named |= p.b == "crate" && IsLink(p.a);
  EXPECT_TRUE(named);
}

TEST_P(CollisionCheckerSuite, ObstaclesAreInTheWorldFrame) {
  // The same crate, with the robot moved 1 m away: no collision.
  const auto checker = Make({BoxAt("crate", Tcp(), 0.10)}, MakePose({1, 0, 0}, 0, 0, 0));
  EXPECT_TRUE(checker->IsStateValid(Ready()));
  const auto moved =
      Make({BoxAt("crate", Tcp() + Eigen::Vector3d(1, 0, 0), 0.10)}, MakePose({1, 0, 0}, 0, 0, 0));
  EXPECT_FALSE(moved->IsStateValid(Ready()));
}

TEST_P(CollisionCheckerSuite, LimitsAndNumbers) {
  const auto checker = Make({});
  Eigen::VectorXd q = Ready();
  int bounded = 0;
  while (!std::isfinite(Model()->upper()[bounded])) ++bounded;
  q[bounded] = Model()->upper()[bounded] + 0.1;  // beyond a joint's upper limit
  EXPECT_FALSE(checker->IsStateValid(q));
  q = Ready();
  q[0] = NAN;
  EXPECT_FALSE(checker->IsStateValid(q));
  EXPECT_FALSE(checker->IsStateValid(Eigen::VectorXd::Zero(3)));
}

TEST_P(CollisionCheckerSuite, SelfCollisionIsACollision) {
  const auto checker = Make({});
  // A configuration folded onto itself: the first of a seeded draw that FCL, without
  // padding, finds in self-collision.
  const auto model = Model();
  const FclChecker exact(model, Pose::Identity(), {});
  SeededRandom rng(5);
  Eigen::VectorXd q = Ready();
  bool folded = false;
  for (int s = 0; s < 20000 && !folded; ++s) {
    for (int i = 0; i < q.size(); ++i) q[i] = rng.Uniform(model->lower()[i], model->upper()[i]);
    folded = !exact.Collisions(q).empty();
  }
  ASSERT_TRUE(folded);
  const auto pairs = checker->Collisions(q);
  ASSERT_FALSE(pairs.empty());
  EXPECT_FALSE(checker->IsStateValid(q));
  for (const auto& p : pairs) {
    EXPECT_TRUE(IsLink(p.a)) << p.a;
    EXPECT_TRUE(IsLink(p.b)) << p.b;
  }
}

TEST_P(CollisionCheckerSuite, MotionThroughAWallIsInvalid) {
  // Turning the base from -1.2 to 1.2 rad sweeps the hand through a thin wall just inside
  // its reach at the ready pose that neither end touches.
  const double reach = Tcp().head<2>().norm();
  const auto checker =
      Make({{"wall", Shape::Box(0.02, 0.4, 1.0), MakePose({reach - 0.01, 0, 0.5}, 0, 0, 0)}});
  Eigen::VectorXd a = Ready(), b = Ready();
  a[0] = -1.2;
  b[0] = 1.2;
  ASSERT_TRUE(checker->IsStateValid(a));
  ASSERT_TRUE(checker->IsStateValid(b));
  EXPECT_FALSE(checker->IsMotionValid(a, b, 0.01));
  EXPECT_TRUE(checker->IsMotionValid(a, a, 0.01));
}

TEST_P(CollisionCheckerSuite, ClonesAnswerTheSame) {
  const auto checker = Make({BoxAt("crate", Tcp(), 0.10)});
  const auto clone = checker->Clone();
  EXPECT_EQ(clone->IsStateValid(Ready()), checker->IsStateValid(Ready()));
  Eigen::VectorXd q = Ready();
  q[0] = 1.5;
  EXPECT_EQ(clone->IsStateValid(q), checker->IsStateValid(q));
  EXPECT_TRUE(clone->IsStateValid(q));
}

}  // namespace mrtmp::motion::test
