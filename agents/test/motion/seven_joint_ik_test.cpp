#include "mrtmp/motion/seven_joint_ik.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "mrtmp/common/scene_generator.h"
#include "mrtmp/motion/grasp.h"
#include "mrtmp/motion/ik.h"
#include "panda.h"

namespace mrtmp::motion::test {
namespace {

Eigen::VectorXd RandomArm(const RobotModel& model, SeededRandom& rng) {
  Eigen::VectorXd q = Ready();
  for (int i = 0; i < 7; ++i) q[i] = rng.Uniform(model.lower()[i], model.upper()[i]);
  return q;
}

std::string PandaUrdf() {
  std::ifstream in(ResolveDataUri("mrtmp://robots/panda.urdf", {}));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Every configuration of the arm is among the closed form's solutions for its own tip pose
// at its own last-joint angle, and every solution is exact and within the limits.
TEST(SevenJointIkTest, RecoversEveryRandomConfigurationExactly) {
  const auto model = PandaModel();
  const int tip = model->LinkIndex("panda_hand_tcp");
  const auto ik = SevenJointIk::ForChain(model, tip);
  ASSERT_TRUE(ik.has_value()) << "the Panda's layout is recognised";
  EXPECT_EQ(ik->chain_joints(), (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  SeededRandom rng(2026);
  constexpr int kTrials = 2000;
  int recovered = 0, solutions = 0;
  std::vector<Eigen::VectorXd> out;
  for (int t = 0; t < kTrials; ++t) {
    const Eigen::VectorXd q = RandomArm(*model, rng);
    const Pose X_BT = model->LinkPose(q, tip);
    out.clear();
    ik->Solve(X_BT, q[6], q, out);
    solutions += static_cast<int>(out.size());
    bool found = false;
    for (const Eigen::VectorXd& s : out) {
      const Pose X = model->LinkPose(s, tip);
      ASSERT_LT((X.translation() - X_BT.translation()).norm(), 1e-6);
      ASSERT_LT((X.linear() - X_BT.linear()).norm(), 1e-6);
      ASSERT_TRUE(model->WithinLimits(s));
      EXPECT_DOUBLE_EQ(s[6], q[6]) << "the free joint stays where it was asked to be";
      EXPECT_DOUBLE_EQ(s[7], q[7]) << "the finger is not part of the chain";
      found = found || (s - q).cwiseAbs().maxCoeff() < 1e-7;
    }
    recovered += found;
  }
  EXPECT_EQ(recovered, kTrials);
  EXPECT_GT(solutions, kTrials) << "other branches come with the configuration itself";
}

// At q2 = 0 the shoulder's first and third joints turn about one axis: the solution
// keeps the base's q1 and puts the rest into q3; the pose is still reached exactly.
TEST(SevenJointIkTest, TheShoulderSingularityStillGivesASolution) {
  const auto model = PandaModel();
  const int tip = model->LinkIndex("panda_hand_tcp");
  const auto ik = SevenJointIk::ForChain(model, tip);
  ASSERT_TRUE(ik.has_value());
  Eigen::VectorXd q = Ready();
  q[0] = 0.3;
  q[1] = 0;
  q[2] = -0.4;
  const Pose X_BT = model->LinkPose(q, tip);
  Eigen::VectorXd base = q;
  base[0] = 0.5;
  std::vector<Eigen::VectorXd> out;
  ASSERT_GE(ik->Solve(X_BT, q[6], base, out), 1);
  bool singular = false;
  for (const Eigen::VectorXd& s : out) {
    EXPECT_LT((model->LinkPose(s, tip).translation() - X_BT.translation()).norm(), 1e-6);
    if (std::abs(s[1]) < 1e-6) {
      singular = true;
      EXPECT_DOUBLE_EQ(s[0], 0.5) << "the base's q1 kept";
      EXPECT_NEAR(s[0] + s[2], q[0] + q[2], 1e-6);
    }
  }
  EXPECT_TRUE(singular);
  // Non-finite input gives no solution.
  out.clear();
  EXPECT_EQ(ik->Solve(X_BT, std::nan(""), base, out), 0);
}

// A pose the arm reaches only in a sliver of the free joint's range (some 0.02 rad, a
// third of the sweep's step), with solutions just past a joint limit at the sweep's values:
// ForEachSolution finds it by damped least squares from those near misses. The pose is
// one of the two such among 20 000 random configurations (seed 5); the other is bounded by
// the arm's reach, with no near miss, and is missed at this step.
TEST(SevenJointIkTest, APoseInASliverOfTheFreeJointIsFoundFromTheNearMisses) {
  const auto model = PandaModel();
  const IkSolver solver(model, "panda_hand_tcp");
  const auto ik = SevenJointIk::ForChain(model, solver.tip());
  ASSERT_TRUE(ik.has_value());
  Eigen::VectorXd q = Ready();
  q.head(7) << -0.18697929295062732, 1.760610571049352, 1.9485101742371937, -3.0691383045716361,
      -0.74795768535513885, 0.47213059640164223, 0.98349624703579064;
  const Pose X = model->LinkPose(q, solver.tip());
  const IkOptions options;
  const double lo = model->lower()[6], hi = model->upper()[6];
  const double step = (hi - lo) / options.free_samples;
  // The sweep from Ready() visits Ready's value, values a step apart outwards, the ends.
  std::vector<double> swept = {lo, hi};
  for (int k = -options.free_samples; k <= options.free_samples; ++k) {
    const double v = Ready()[6] + k * step;
    if (v >= lo && v <= hi) swept.push_back(v);
  }
  std::vector<Eigen::VectorXd> out;
  std::vector<SevenJointIk::NearMiss> near;
  for (const double v : swept) ASSERT_EQ(ik->Solve(X, v, Ready(), out, &near), 0) << v;
  ASSERT_FALSE(near.empty());
  int solvable = 0;
  for (int k = 0; k <= 4000; ++k) solvable += ik->Solve(X, lo + (hi - lo) * k / 4000, q, out) > 0;
  ASSERT_LE(solvable, 20) << "a sliver of the range";

  const auto found = solver.Solutions(X, Ready(), 1, 0, {}, 0.3, options);
  ASSERT_EQ(found.size(), 1u);
  const Pose got = model->LinkPose(found[0], solver.tip());
  EXPECT_LT((got.translation() - X.translation()).norm(), 1e-4);
  EXPECT_TRUE(model->WithinLimits(found[0]));
}

// A chain of another layout has no closed form here, and the solver falls back to damped
// least squares: the tip at link 5 (five joints), and a Panda whose joint 5 is moved off
// the plane of the elbow (the wrist point no longer in it).
TEST(SevenJointIkTest, AnotherLayoutIsLeftToTheNumericalSolver) {
  const auto panda = PandaModel();
  EXPECT_FALSE(SevenJointIk::ForChain(panda, panda->LinkIndex("panda_link5")).has_value());
  EXPECT_FALSE(SevenJointIk::ForChain(panda, -1).has_value());
  std::string urdf = PandaUrdf();
  const std::string joint5 = R"(<origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>)";
  ASSERT_NE(urdf.find(joint5), std::string::npos);
  urdf.replace(urdf.find(joint5), joint5.size(),
               R"(<origin xyz="-0.0825 0.384 0.03" rpy="-1.5707963267948966 0 0"/>)");
  const auto skewed = std::make_shared<const RobotModel>(ParseRobotDescription(urdf, "skewed"));
  const int tip = skewed->LinkIndex("panda_hand_tcp");
  EXPECT_FALSE(SevenJointIk::ForChain(skewed, tip).has_value());
  const IkSolver solver(skewed, "panda_hand_tcp");
  EXPECT_FALSE(solver.has_closed_form());
  EXPECT_TRUE(IkSolver(panda, "panda_hand_tcp").has_closed_form());
  const Pose target = skewed->LinkPose(Ready(), tip);
  Eigen::VectorXd seed = Ready();
  seed[0] += 0.2;
  const IkResult r = solver.Solve(target, seed);
  ASSERT_EQ(r.status, IkStatus::kSolved);
  EXPECT_LT((skewed->LinkPose(r.q, tip).translation() - target.translation()).norm(), 1e-4);
}

// The sweep of the free joint solves more poses than damped least squares with its ten
// restarts, over grasp poses across the table (the poses the task planner asks for) and
// tip poses of random configurations. It misses a pose only where its solutions lie in a
// window of the free joint narrower than the sweep's step, or where the numerical solution
// sits on a joint limit that the exact one would pass (4 of these 4 260 poses).
TEST(SevenJointIkTest, TheSweepSolvesMoreThanTheNumericalSolver) {
  const auto model = PandaModel();
  const IkSolver ik(model, "panda_hand_tcp");
  ASSERT_TRUE(ik.has_closed_form());
  IkOptions numeric;
  numeric.closed_form = false;
  SeededRandom rng(77);
  std::vector<Pose> targets;
  for (int t = 0; t < 300; ++t)
    targets.push_back(model->LinkPose(RandomArm(*model, rng), ik.tip()));
  for (int t = 0; t < 120; ++t) {
    const SceneObject can{"can",
                          Shape::Cylinder(0.03, 0.12),
                          MakePose({rng.Uniform(0.2, 0.8), rng.Uniform(-0.6, 0.6), 0.06}, 0, 0, 0),
                          0.2,
                          {}};
    for (const double angle : GraspAngles(11)) {
      for (const bool flipped : {false, true}) {
        if (const auto g = MakeSideGrasp(can, Pose::Identity(), angle, flipped))
          targets.push_back(g->X_WG);
      }
      if (const auto g = MakeTopGrasp(can, Pose::Identity(), angle)) targets.push_back(g->X_WG);
    }
  }
  // Under a sanitizer every 8th target: there the code paths matter, not the statistics.
  const std::size_t stride = MRTMP_TEST_SANITIZED ? 8 : 1;
  int numeric_solved = 0, closed_solved = 0, only_numeric = 0;
  for (std::size_t k = 0; k < targets.size(); k += stride) {
    const Pose& X = targets[k];
    const bool n = ik.Solve(X, Ready(), numeric).status == IkStatus::kSolved;
    const IkResult c = ik.Solve(X, Ready());
    const bool s = c.status == IkStatus::kSolved;
    numeric_solved += n;
    closed_solved += s;
    only_numeric += n && !s;
    if (s) {
      const Pose got = model->LinkPose(c.q, ik.tip());
      EXPECT_LT((got.translation() - X.translation()).norm(), 1e-4);
    }
  }
  RecordProperty("numeric", numeric_solved);
  RecordProperty("closed_form", closed_solved);
  EXPECT_LE(only_numeric, 4) << numeric_solved << " solved numerically, " << closed_solved
                             << " in closed form, of " << targets.size() / stride;
  EXPECT_GT(closed_solved, numeric_solved + 50 / static_cast<int>(stride));
}

}  // namespace
}  // namespace mrtmp::motion::test
