#include <gtest/gtest.h>

#include "mrtmp/common/scene_generator.h"
#include "mrtmp/motion/grasp.h"
#include "mrtmp/motion/ik.h"
#include "panda.h"

namespace mrtmp::motion::test {
namespace {

IkSolver PandaSolver() { return IkSolver(PandaModel(), "panda_hand_tcp"); }

// Damped least squares, on the chain that also has a closed form.
IkOptions Numeric() {
  IkOptions o;
  o.closed_form = false;
  return o;
}

// Of `trials` tip poses of random configurations of the chain (the other joints at
// `start`), how many `ik` solves from `start`; each solution reaches its pose (0.1 mm, 1
// mrad) within the limits and leaves the joints off the chain as they were.
int SolvedOfRandomPoses(const RobotModel& model, const IkSolver& ik, const Eigen::VectorXd& start,
                        const IkOptions& options, std::uint64_t seed, int trials) {
  SeededRandom rng(seed);
  int solved = 0;
  for (int t = 0; t < trials; ++t) {
    Eigen::VectorXd q = start;
    for (int i : ik.chain_joints()) q[i] = rng.Uniform(model.lower()[i], model.upper()[i]);
    const Pose target = model.LinkPose(q, ik.tip());
    const IkResult r = ik.Solve(target, start, options);
    if (r.status != IkStatus::kSolved) continue;
    ++solved;
    const Pose got = model.LinkPose(r.q, ik.tip());
    EXPECT_LT((got.translation() - target.translation()).norm(), 1e-4);
    EXPECT_LT(Eigen::AngleAxisd(got.rotation() * target.rotation().transpose()).angle(), 1e-3);
    EXPECT_TRUE(model.WithinLimits(r.q));
    for (int j = 0; j < q.size(); ++j) {
      const auto& chain = ik.chain_joints();
      if (std::find(chain.begin(), chain.end(), j) != chain.end()) continue;
      EXPECT_DOUBLE_EQ(r.q[j], start[j]) << "joint " << j << " is not part of the chain";
    }
  }
  return solved;
}

TEST(IkTest, ChainIsTheSevenArmJoints) {
  const IkSolver ik = PandaSolver();
  EXPECT_EQ(ik.chain_joints(), (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_GT(ik.reach(), 0.9);
  EXPECT_LT(ik.reach(), 1.3);
  EXPECT_THROW(IkSolver(PandaModel(), "no_such_link"), std::invalid_argument);
}

TEST(IkTest, RecoversPosesOfRandomConfigurations) {
  const auto model = PandaModel();
  const IkSolver ik = PandaSolver();
  for (const IkOptions& o : {IkOptions{}, Numeric()}) {
    SCOPED_TRACE(o.closed_form ? "closed form" : "numeric");
    constexpr int kTrials = 50;
    const int solved = SolvedOfRandomPoses(*model, ik, Ready(), o, 11, kTrials);
    // Every target is reachable by construction; a numerical solver may still miss a few.
    EXPECT_GE(solved, o.closed_form ? kTrials : kTrials * 9 / 10);
  }
}

TEST(IkTest, FailsClearlyWhenNoSolutionExists) {
  const IkSolver ik = PandaSolver();
  // Two metres away: refused before iterating.
  IkResult far = ik.Solve(MakePose({2.0, 0, 0.5}, 0, 0, 0), Ready());
  EXPECT_EQ(far.status, IkStatus::kOutOfReach);
  EXPECT_EQ(far.iterations, 0);
  // Within reach of the shoulder but inside the base, pointing up: no solution, after
  // every attempt (numerically), or every value of the free joint (in closed form).
  IkOptions quick;
  quick.attempts = 3;
  quick.closed_form = false;
  const Pose inside_base = MakePose({0, 0, 0.05}, M_PI, 0, 0);
  const IkResult inside = ik.Solve(inside_base, Ready(), quick);
  EXPECT_EQ(inside.status, IkStatus::kNoSolution);
  EXPECT_EQ(inside.attempts, 3);
  EXPECT_STREQ(IkStatusName(inside.status), "no solution");
  IkOptions closed;
  closed.free_samples = 10;
  const IkResult exact = ik.Solve(inside_base, Ready(), closed);
  EXPECT_EQ(exact.status, IkStatus::kNoSolution);
  EXPECT_GE(exact.attempts, 12) << "the seed's value, the sweep, the ends, then the seed";
  EXPECT_LE(exact.attempts, 14);
}

TEST(IkTest, AcceptCanRefuseSolutionsAndSeedsMakeItDeterministic) {
  const auto model = PandaModel();
  const IkSolver ik = PandaSolver();
  const Pose target = model->LinkPose(Ready(), ik.tip());
  for (const IkOptions& o : {IkOptions{}, Numeric()}) {
    SCOPED_TRACE(o.closed_form ? "closed form" : "numeric");
    const IkResult refused =
        ik.Solve(target, Ready(), o, [](const Eigen::VectorXd&) { return false; });
    EXPECT_EQ(refused.status, IkStatus::kNoSolution);
    // Elbow-restricted: only solutions with joint 1 > 0.3 are accepted.
    const auto accept = [](const Eigen::VectorXd& q) { return q[0] > 0.3; };
    const IkResult a = ik.Solve(target, Ready(), o, accept);
    const IkResult b = ik.Solve(target, Ready(), o, accept);
    ASSERT_EQ(a.status, IkStatus::kSolved);
    EXPECT_GT(a.q[0], 0.3);
    EXPECT_TRUE(a.q.isApprox(b.q, 0)) << "same options, same answer";
  }
  // A seed near a solution gets one next to it (the straight moves of the motion layer
  // rely on it), by damped least squares from the seed first: the free joint moves with
  // the others, which no exact solution at the seed's value of it would do.
  Eigen::VectorXd near = Ready();
  near.head(6).array() += 0.05;
  const IkResult next = ik.Solve(target, near);
  ASSERT_EQ(next.status, IkStatus::kSolved);
  EXPECT_LT((next.q - Ready()).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_NE(next.q[6], near[6]);
  EXPECT_EQ(next.attempts, 1);
}

// A grasp pose has solutions on several branches of the arm: the redundant joint and the
// elbow and wrist. Solutions finds distinct ones, each exact and within the limits; when
// the start's own branch is refused, the others remain.
// The UR5e (six joints, no closed form here): damped least squares recovers the poses of
// random configurations of its own, and finds the ready pose's target on several branches
// (shoulder, elbow, wrist), each within the limits.
TEST(IkTest, TheUr5eReachesRandomPosesOfItsOwn) {
  const auto model = std::make_shared<const RobotModel>(
      LoadRobotDescription(ResolveDataUri("mrtmp://robots/ur5e.urdf", {}).string()));
  const IkSolver ik(model, model->description().Config().tool_frame);
  EXPECT_EQ(ik.chain_joints().size(), 6u);
  EXPECT_FALSE(ik.has_closed_form());
  const Eigen::VectorXd ready =
      Eigen::Map<const Eigen::VectorXd>(model->description().Config().ready.data(), model->num_q());
  constexpr int kTrials = 50;
  EXPECT_GE(SolvedOfRandomPoses(*model, ik, ready, {}, 17, kTrials), kTrials * 9 / 10);
  const Pose target = model->LinkPose(ready, ik.tip());
  const auto all = ik.Solutions(target, ready, 4, 12, {}, 0.3);
  ASSERT_GE(all.size(), 2u) << "more than one branch";
  for (const auto& q : all)
    EXPECT_LT((model->LinkPose(q, ik.tip()).translation() - target.translation()).norm(), 1e-4);
}

TEST(IkTest, SolutionsOnSeveralBranchesOfTheArm) {
  const auto model = PandaModel();
  const IkSolver ik = PandaSolver();
  const Pose target = model->LinkPose(Ready(), ik.tip());
  for (const IkOptions& o : {IkOptions{}, Numeric()}) {
    SCOPED_TRACE(o.closed_form ? "closed form" : "numeric");
    const auto all = ik.Solutions(target, Ready(), 4, 12, {}, 0.3, o);
    ASSERT_GE(all.size(), 3u);
    for (std::size_t a = 0; a < all.size(); ++a) {
      const Pose got = model->LinkPose(all[a], ik.tip());
      EXPECT_LT((got.translation() - target.translation()).norm(), 1e-4);
      EXPECT_TRUE(model->WithinLimits(all[a]));
      for (std::size_t b = 0; b < a; ++b)
        EXPECT_GE((all[a] - all[b]).head(7).cwiseAbs().maxCoeff(), 0.3) << a << " and " << b;
    }
    EXPECT_LT((all[0] - Ready()).head(7).norm(), 1e-3) << "the start's own branch first";
    // The redundant joint (the last) kept away from the start's value: other branches.
    const auto away = [&](const Eigen::VectorXd& q) { return std::abs(q[6] - Ready()[6]) > 0.5; };
    const auto others = ik.Solutions(target, Ready(), 2, 12, away, 0.3, o);
    ASSERT_FALSE(others.empty());
    for (const auto& q : others) EXPECT_TRUE(away(q));
    // Lazily: a visitor that stops at the first solves no more.
    int visited = 0;
    EXPECT_EQ(ik.ForEachSolution(target, Ready(), 12, {}, 0.3, o,
                                 [&](const Eigen::VectorXd&) { return ++visited < 1; }),
              1);
  }
  // The seeds: the start first, then spread, all within the limits, deterministic.
  const auto seeds = ik.BranchSeeds(Ready(), 12);
  ASSERT_EQ(seeds.size(), 12u);
  EXPECT_TRUE(seeds[0].isApprox(Ready()));
  for (const auto& q : seeds) EXPECT_TRUE(model->WithinLimits(q));
  EXPECT_TRUE(ik.BranchSeeds(Ready(), 12)[11].isApprox(seeds[11], 0));
}

// A pose within the chain's reach that no configuration takes (the tool at the base's own
// axis, pointing down into it): every attempt stalls in a local minimum and is given up
// after a few iterations without progress instead of running all of them.
TEST(IkTest, AStalledAttemptIsGivenUpEarly) {
  const IkSolver ik = PandaSolver();
  const Pose inside = MakePose({0.0, 0.0, 0.05}, M_PI, 0, 0);
  IkOptions o;
  o.closed_form = false;
  const IkResult r = ik.Solve(inside, Ready(), o);
  ASSERT_EQ(r.status, IkStatus::kNoSolution);
  EXPECT_EQ(r.attempts, o.attempts);
  EXPECT_LT(r.iterations, o.attempts * o.max_iterations / 2)
      << "stalled attempts end early; a reachable pose still solves";
  EXPECT_EQ(ik.Solve(PandaModel()->LinkPose(Ready(), ik.tip()), Ready(), o).status,
            IkStatus::kSolved);
}

SceneObject Can(const Eigen::Vector3d& p) {
  return {"can", Shape::Cylinder(0.03, 0.12), MakePose(p, 0, 0, 0), 0.2, {}};
}

TEST(GraspTest, SideGraspGeometry) {
  const Pose X_WB = MakePose({-0.55, 0, 0.75}, 0, 0, 0);
  const auto g = MakeSideGrasp(Can({0, 0.1, 0.81}), X_WB, 0.0, false);
  ASSERT_TRUE(g) << g.error();
  const Eigen::Vector3d approach = g->X_WG.rotation().col(2);
  EXPECT_NEAR(approach.z(), 0, 1e-12) << "hand horizontal";
  EXPECT_NEAR(g->X_WG.rotation().col(1).z(), 0, 1e-12) << "fingers close horizontally";
  EXPECT_NEAR(approach.dot(Eigen::Vector3d(0.55, 0.1, 0).normalized()), 1, 1e-12)
      << "straight from the robot";
  EXPECT_TRUE(g->X_WG.translation().isApprox(Eigen::Vector3d(0, 0.1, 0.81)));
  EXPECT_NEAR((g->X_WG.translation() - g->X_WPre.translation()).norm(), 0.10, 1e-12);
  EXPECT_NEAR(g->X_WLift.translation().z() - g->X_WG.translation().z(), 0.10, 1e-12);
  EXPECT_DOUBLE_EQ(g->width, 0.06);
  EXPECT_DOUBLE_EQ(g->opening, 0.07);
  // The grasped object in the TCP frame: the TCP sits on its axis.
  EXPECT_NEAR(g->X_TO.translation().norm(), 0, 1e-12);
  // At +pi/2 the hand comes from the side, square to the line robot-object.
  const auto side = MakeSideGrasp(Can({0, 0.1, 0.81}), X_WB, M_PI / 2, false);
  EXPECT_NEAR(side->X_WG.rotation().col(2).dot(Eigen::Vector3d(0.55, 0.1, 0).normalized()), 0,
              1e-12);
  // Flipped: the same approach, the hand turned over.
  const auto flip = MakeSideGrasp(Can({0, 0.1, 0.81}), X_WB, 0.0, true);
  EXPECT_TRUE(flip->X_WG.rotation().col(2).isApprox(approach));
  EXPECT_TRUE(flip->X_WG.rotation().col(0).isApprox(-g->X_WG.rotation().col(0)));
  EXPECT_EQ(GraspAngles(11).size(), 11u);
  EXPECT_DOUBLE_EQ(GraspAngles(11).front(), -M_PI / 2);
  EXPECT_DOUBLE_EQ(GraspAngles(11).back(), M_PI / 2);
}

TEST(GraspTest, BoxWidthDependsOnTheAngleAndTooWideIsRefused) {
  const Pose X_WB = Pose::Identity();
  SceneObject box{"b", Shape::Box(0.05, 0.07, 0.12), MakePose({0.5, 0, 0.06}, 0, 0, 0), 0.2, {}};
  // Approaching along x: the fingers span the box's y side.
  EXPECT_NEAR(MakeSideGrasp(box, X_WB, 0, false)->width, 0.07, 1e-12);
  EXPECT_NEAR(MakeSideGrasp(box, X_WB, M_PI / 2, false)->width, 0.05, 1e-12);
  box.shape = Shape::Box(0.05, 0.09, 0.12);
  GraspOptions hand;
  hand.max_opening = 0.08;
  const auto wide = MakeSideGrasp(box, X_WB, 0, false, hand);
  ASSERT_FALSE(wide);
  EXPECT_NE(wide.error().find("wide"), std::string::npos);
  SceneObject lying = Can({0.5, 0, 0.03});
  lying.X_WO = MakePose({0.5, 0, 0.03}, M_PI / 2, 0, 0);
  ASSERT_FALSE(MakeSideGrasp(lying, X_WB, 0, false));
}

// From above an upright can: the hand points down, the fingers close horizontally across
// it, the TCP stops where the palm keeps its clearance above the top (at most half way),
// pre-grasp and lift straight above.
TEST(GraspTest, TopGraspGeometry) {
  const Pose X_WB = MakePose({-0.55, 0, 0.75}, 0, 0, 0);
  GraspOptions o;
  o.palm_distance = 0.045;
  const auto g = MakeTopGrasp(Can({0, 0.1, 0.81}), X_WB, 0.0, o);
  ASSERT_TRUE(g) << g.error();
  EXPECT_EQ(g->family, GraspFamily::kTop);
  EXPECT_TRUE(g->X_WG.rotation().col(2).isApprox(-Eigen::Vector3d::UnitZ())) << "pointing down";
  const Eigen::Vector3d y = g->X_WG.rotation().col(1);
  EXPECT_NEAR(y.z(), 0, 1e-12);
  EXPECT_NEAR(y.dot(Eigen::Vector3d(0.55, 0.1, 0).normalized()), 0, 1e-12)
      << "angle 0 closes across the line from the base";
  EXPECT_TRUE(g->X_WG.rotation().isUnitary(1e-12));
  EXPECT_NEAR(g->X_WG.rotation().determinant(), 1, 1e-12);
  // Top at 0.87; the palm 0.045 above the TCP keeps 0.008 of clearance.
  EXPECT_NEAR(g->X_WG.translation().z(), 0.87 - (0.045 - o.palm_clearance), 1e-12);
  EXPECT_NEAR(g->X_WPre.translation().z() - g->X_WG.translation().z(), o.pregrasp_distance, 1e-12);
  EXPECT_NEAR(g->X_WLift.translation().z() - g->X_WG.translation().z(), o.lift_height, 1e-12);
  EXPECT_DOUBLE_EQ(g->width, 0.06);
  // Every closing angle over the full turn for a can; the object in the TCP frame is fixed.
  EXPECT_EQ(TopGraspAngles(Can({0, 0.1, 0.81}), X_WB, 8).size(), 8u);
  EXPECT_TRUE((g->X_WG * g->X_TO).isApprox(Can({0, 0.1, 0.81}).X_WO));
}

// A box from above closes along its horizontal sides only where it fits the hand; a box
// resting on its side is a lying grasp; a leaning object has no grasp from above.
TEST(GraspTest, BoxesFromAboveAndObjectsThatLean) {
  const Pose X_WB = Pose::Identity();
  SceneObject box{"b", Shape::Box(0.05, 0.09, 0.12), MakePose({0.5, 0, 0.81}, 0, 0, 0), 0.2, {}};
  const auto angles = TopGraspAngles(box, X_WB, 8);
  ASSERT_EQ(angles.size(), 4u);
  GraspOptions hand;
  hand.max_opening = 0.08;
  int fits = 0;
  for (double a : angles) {
    const auto g = MakeTopGrasp(box, X_WB, a, hand);
    if (!g) {
      EXPECT_NE(g.error().find("wide"), std::string::npos) << g.error();
      continue;
    }
    ++fits;
    EXPECT_NEAR(g->width, 0.05, 1e-9) << "across the narrow side";
  }
  EXPECT_EQ(fits, 2) << "the narrow side, both ways round";
  // On its side: the 0.12 side along x, the 0.09 one up.
  box.X_WO = MakePose({0.5, 0, 0.795}, M_PI / 2, 0, 0);
  const auto on_side = TopGraspAngles(box, X_WB, 8);
  ASSERT_EQ(on_side.size(), 4u);
  bool lying = false;
  for (double a : on_side) {
    const auto g = MakeTopGrasp(box, X_WB, a, hand);
    if (g) lying = lying || g->family == GraspFamily::kLying;
  }
  EXPECT_TRUE(lying);
  SceneObject leaning = Can({0.5, 0, 0.84});
  leaning.X_WO = MakePose({0.5, 0, 0.84}, 0.7, 0, 0);
  EXPECT_TRUE(TopGraspAngles(leaning, X_WB, 8).empty());
  const auto refused = MakeTopGrasp(leaning, X_WB, 0);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("neither upright nor lying"), std::string::npos);
}

// A can lying on its side is taken from above across its diameter, never along its axis.
TEST(GraspTest, ALyingCanIsClosedOnAcrossItsDiameter) {
  const Pose X_WB = Pose::Identity();
  SceneObject can = Can({0.5, 0.1, 0.78});
  can.X_WO = MakePose({0.5, 0.1, 0.78}, M_PI / 2, 0, 0.4);  // its axis horizontal
  EXPECT_FALSE(MakeSideGrasp(can, X_WB, 0, false));
  const auto angles = TopGraspAngles(can, X_WB, 8);
  ASSERT_EQ(angles.size(), 2u);
  const Eigen::Vector3d axis = can.X_WO.rotation().col(2);
  for (double a : angles) {
    const auto g = MakeTopGrasp(can, X_WB, a);
    ASSERT_TRUE(g) << g.error();
    EXPECT_EQ(g->family, GraspFamily::kLying);
    EXPECT_NEAR(g->X_WG.rotation().col(1).dot(axis), 0, 1e-9);
    EXPECT_DOUBLE_EQ(g->width, 0.06);
    EXPECT_NEAR(g->X_WG.translation().z(), 0.78, 1e-9) << "at most half way down: its axis";
  }
  const auto along = MakeTopGrasp(can, X_WB, angles[0] + M_PI / 2);
  ASSERT_FALSE(along);
  EXPECT_NE(along.error().find("diameter"), std::string::npos);
  EXPECT_STREQ(GraspFamilyName(GraspFamily::kLying), "lying");
}

TEST(GraspTest, GraspsOfAGeneratedSceneAreReachable) {
  const Scene scene = GenerateClutterScene({});
  const auto model = PandaModel();
  const IkSolver ik = PandaSolver();
  const SceneRobot& r1 = scene.robots[0];
  int reachable = 0, tried = 0;
  for (const auto& o : scene.objects) {
    const double d = (o.X_WO.translation() - r1.X_WB.translation()).head<2>().norm();
    if (d > 0.7) continue;
    ++tried;
    bool found = false;
    for (double angle : GraspAngles(11)) {
      for (bool flipped : {false, true}) {
        const auto g = MakeSideGrasp(o, r1.X_WB, angle, flipped);
        if (!g || found) continue;  // a box may be too wide across at some angles
        found = ik.Solve(r1.X_WB.inverse() * g->X_WG, Ready()).status == IkStatus::kSolved;
      }
    }
    reachable += found;
  }
  ASSERT_GT(tried, 0);
  EXPECT_EQ(reachable, tried) << "every object within 0.7 m has a side grasp the arm reaches";
}

TEST(GraspTest, SlotsAndPlacements) {
  SafeRegion region{"safe", MakePose({-0.7, -0.45, 0.75}, 0, 0, 0.3), 0.3, 0.3, {}};
  const auto slots = SafeSlots(region, 0.08);
  ASSERT_EQ(slots.size(), 9u);
  for (const auto& s : slots) {
    EXPECT_TRUE(PointInConvexPolygon(RectangleFootprint(region.X_WS, 0.15, 0.15), s.head<2>()));
    EXPECT_DOUBLE_EQ(s.z(), 0.75);
  }
  const Pose X_WB = MakePose({-0.55, 0, 0.75}, 0, 0, 0);
  const SceneObject can = Can({0, 0.1, 0.81});
  const auto g = MakeSideGrasp(can, X_WB, 0.4, false);
  const Placement p = MakePlacement(can, g->X_TO, slots[4], X_WB);
  const Pose X_WO = p.X_WG * g->X_TO;
  EXPECT_NEAR((X_WO.translation().head<2>() - slots[4].head<2>()).norm(), 0, 1e-12);
  EXPECT_NEAR(LowestPoint(can.shape, X_WO), 0.755, 1e-9) << "half a centimetre above the surface";
  EXPECT_NEAR(TiltOf(X_WO.rotation()), 0, 1e-12);
  EXPECT_NEAR(p.X_WG.rotation().col(2).z(), 0, 1e-9) << "hand still horizontal";
  EXPECT_NEAR(p.X_WPre.translation().z() - p.X_WG.translation().z(), 0.10, 1e-12);
}

}  // namespace
}  // namespace mrtmp::motion::test
