#include "mrtmp/motion/planner.h"

#include <algorithm>
#include <limits>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "mrtmp/common/joint_spline.h"

#include "mrtmp/motion/fcl_checker.h"
#include "mrtmp/motion/sphere_checker.h"
#include "mrtmp/motion/trajectory.h"
#include "panda.h"

namespace mrtmp::motion::test {
namespace {

// Turning the base from -1.2 to 1.2 rad would sweep the hand through this wall.
std::vector<Obstacle> Wall() {
  return {{"wall", Shape::Box(0.02, 0.4, 1.0), MakePose({0.30, 0, 0.5}, 0, 0, 0)}};
}

Eigen::VectorXd Turned(double q0) {
  Eigen::VectorXd q = Ready();
  q[0] = q0;
  return q;
}

MotionPlanner Planner(const std::vector<Obstacle>& obstacles, PlannerOptions options = {},
                      bool spheres = false) {
  std::unique_ptr<CollisionChecker> checker;
  if (spheres) {
    checker = std::make_unique<SphereChecker>(PandaModel(), Pose::Identity(), obstacles);
  } else {
    checker = std::make_unique<FclChecker>(PandaModel(), Pose::Identity(), obstacles);
  }
  return MotionPlanner(PandaModel(), std::move(checker), "panda_hand_tcp", options);
}

// The planners' common behaviour, for OMPL's RRT-Connect and the lean one, checking with
// FCL or with the spheres.
struct PlannerCase {
  std::string planner;
  bool spheres;
};

class PlannerSuite : public ::testing::TestWithParam<PlannerCase> {
 protected:
  MotionPlanner Planner(const std::vector<Obstacle>& obstacles, PlannerOptions options = {}) const {
    options.planner = GetParam().planner;
    return test::Planner(obstacles, options, GetParam().spheres);
  }
};

INSTANTIATE_TEST_SUITE_P(
    Planners, PlannerSuite,
    ::testing::Values(PlannerCase{"rrtconnect", false}, PlannerCase{"lean", false},
                      PlannerCase{"lean", true}, PlannerCase{"rrtconnect", true}),
    [](const auto& info) {
      return info.param.planner + (info.param.spheres ? "_spheres" : "_fcl");
    });

// An independent check of a path, finer than the planner's own.
bool Valid(const std::vector<Obstacle>& obstacles, const std::vector<Eigen::VectorXd>& path) {
  FclChecker judge(PandaModel(), Pose::Identity(), obstacles);
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (!judge.IsMotionValidWithin(path[i], path[i + 1], 0.0005)) return false;
  }
  return !path.empty();
}

TEST_P(PlannerSuite, StraightSegmentWhenNothingIsInTheWay) {
  MotionPlanner planner = Planner({});
  const PlanResult r = planner.Plan({Turned(-1.2), Turned(1.2), std::nullopt, 1.0});
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.detail;
  EXPECT_TRUE(r.direct);
  EXPECT_EQ(r.path.size(), 2u);
}

TEST_P(PlannerSuite, PlansAroundAWallAndThePathPassesAnIndependentCheck) {
  MotionPlanner planner = Planner(Wall());
  const PlanResult r = planner.Plan({Turned(-1.2), Turned(1.2), std::nullopt, 5.0});
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.detail;
  EXPECT_FALSE(r.direct);
  EXPECT_TRUE(r.path.front().isApprox(Turned(-1.2)));
  EXPECT_TRUE(r.path.back().isApprox(Turned(1.2)));
  EXPECT_TRUE(Valid(Wall(), r.path));
  for (const auto& q : r.path) EXPECT_DOUBLE_EQ(q[7], 0.04) << "the finger is not planned";
}

TEST_P(PlannerSuite, TheHeartbeatBeatsDuringTheSearchAndChangesNothing) {
  int beats = 0;
  PlannerOptions beating;
  beating.heartbeat = [&] { ++beats; };
  MotionPlanner planner = Planner(Wall(), beating);
  const PlanResult r = planner.Plan({Turned(-1.2), Turned(1.2), std::nullopt, 5.0});
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.detail;
  ASSERT_FALSE(r.direct);
  EXPECT_GT(beats, 1) << "once for the request, then at the search's steps";
  // The same request without a heartbeat gives the same path: it only watches.
  MotionPlanner quiet = Planner(Wall());
  const PlanResult q = quiet.Plan({Turned(-1.2), Turned(1.2), std::nullopt, 5.0});
  ASSERT_EQ(q.path.size(), r.path.size());
  for (std::size_t i = 0; i < q.path.size(); ++i) EXPECT_TRUE(q.path[i].isApprox(r.path[i]));
}

TEST_P(PlannerSuite, InfeasibleRequestsFailFastWithTheReason) {
  MotionPlanner planner = Planner(Wall());
  // Start in collision: the hand in the wall.
  const PlanResult bad_start = planner.Plan({Turned(0.0), Turned(1.2), std::nullopt, 5.0});
  EXPECT_EQ(bad_start.status, PlanStatus::kStartInvalid);
  EXPECT_NE(bad_start.detail.find("wall"), std::string::npos) << bad_start.detail;
  const PlanResult bad_goal = planner.Plan({Turned(1.2), Turned(0.0), std::nullopt, 5.0});
  EXPECT_EQ(bad_goal.status, PlanStatus::kGoalInvalid);
  EXPECT_NE(bad_goal.detail.find("wall"), std::string::npos);
  Eigen::VectorXd beyond = Turned(1.2);
  beyond[3] = 0.5;
  EXPECT_EQ(planner.Plan({Turned(1.2), beyond, std::nullopt, 5.0}).status,
            PlanStatus::kGoalInvalid);
  const PlanResult far =
      planner.Plan({Turned(1.2), std::nullopt, MakePose({2, 0, 0.5}, 0, 0, 0), 5.0});
  EXPECT_EQ(far.status, PlanStatus::kGoalUnreachable);
  // All four answered without planning: far below the 5 s budget each.
  for (const auto* r : {&bad_start, &bad_goal, &far}) EXPECT_LT(r->planning_s, 0.5);
}

TEST_P(PlannerSuite, GoalPoseIsReachedThroughCollisionFreeIk) {
  MotionPlanner planner = Planner(Wall());
  const auto model = PandaModel();
  const int tcp = model->LinkIndex("panda_hand_tcp");
  const Pose target = model->LinkPose(Turned(1.2), tcp);
  const PlanResult r = planner.Plan({Turned(-1.2), std::nullopt, target, 5.0});
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.detail;
  const Pose reached = model->LinkPose(r.path.back(), tcp);
  EXPECT_LT((reached.translation() - target.translation()).norm(), 1e-3);
  EXPECT_TRUE(Valid(Wall(), r.path));
}

TEST_P(PlannerSuite, NoTimeNoPath) {
  MotionPlanner planner = Planner(Wall());
  const PlanResult r = planner.Plan({Turned(-1.2), Turned(1.2), std::nullopt, 0.0});
  EXPECT_EQ(r.status, PlanStatus::kTimedOut);
  EXPECT_TRUE(r.path.empty());
}

TEST_P(PlannerSuite, SameSeedSamePath) {
  PlannerOptions o;
  o.seed = 42;
  MotionPlanner a = Planner(Wall(), o), b = Planner(Wall(), o);
  const PlanResult ra = a.Plan({Turned(-1.2), Turned(1.2), std::nullopt, 5.0});
  const PlanResult rb = b.Plan({Turned(-1.2), Turned(1.2), std::nullopt, 5.0});
  ASSERT_EQ(ra.status, PlanStatus::kSolved);
  ASSERT_EQ(ra.path.size(), rb.path.size());
  for (std::size_t i = 0; i < ra.path.size(); ++i)
    EXPECT_TRUE(ra.path[i].isApprox(rb.path[i], 0)) << i;
}

TEST(PlannerTest, UnknownPlannerIsAConfigError) {
  PlannerOptions o;
  o.planner = "astar";
  EXPECT_THROW(Planner({}, o), ConfigError);
  o.planner = "prm";
  EXPECT_THROW(Planner({}, o), ConfigError) << "PRM solves with a thread of its own";
  for (const char* name : {"rrt", "bitrrt", "kpiece1"}) {
    o.planner = name;
    MotionPlanner p = Planner(Wall(), o);
    const PlanResult r = p.Plan({Turned(-1.2), Turned(1.2), std::nullopt, 10.0});
    EXPECT_EQ(r.status, PlanStatus::kSolved) << name << ": " << r.detail;
    EXPECT_TRUE(Valid(Wall(), r.path)) << name;
  }
}

// The Panda's published accelerations (panda.limits.yaml) and a path of three segments
// whose middle one is short and turns another joint: the trajectory tests' case.
Eigen::VectorXd PandaAccelerations() {
  Eigen::VectorXd amax(8);
  amax << 15, 7.5, 10, 12.5, 15, 20, 20, 1;
  return amax;
}

std::vector<Eigen::VectorXd> ThreeCorners() {
  std::vector<Eigen::VectorXd> path{Turned(-1.2), Turned(0.3), Turned(0.31), Turned(1.2)};
  path[2][3] = -1.5;
  return path;
}

// Distance of a state from a piecewise-linear path.
double OffPath(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& q) {
  double best = 1e9;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::VectorXd d = path[i + 1] - path[i];
    const double len2 = d.squaredNorm();
    const double u = len2 > 0 ? std::clamp((q - path[i]).dot(d) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (q - (path[i] + u * d)).norm());
  }
  return best;
}

// Through the waypoints: within the velocity and acceleration limits (by finite
// differences of its samples), at rest at both ends, never farther from the path than the
// corner deviation, faster than stopping at every waypoint, and exactly the trapezoid on
// a single straight segment.
TEST(TrajectoryTest, ThroughTheWaypointsWithinTheLimits) {
  const Eigen::VectorXd vmax = PandaModel()->velocity(), amax = PandaAccelerations();
  std::vector<Eigen::VectorXd> path = ThreeCorners();
  path.push_back(path.back());  // a repeated waypoint changes nothing
  const double dt = 0.002, deviation = 0.05;
  const Trajectory traj = TimeParameterizeAlongPath(path, vmax, amax, deviation, dt);
  const Trajectory stopping = TimeParameterize(path, vmax, amax, dt);
  EXPECT_TRUE(traj.q.front().isApprox(path.front()));
  EXPECT_TRUE(traj.q.back().isApprox(path.back()));
  EXPECT_LT(traj.qd.front().norm(), 1e-9);
  EXPECT_LT(traj.qd.back().norm(), 1e-9);
  EXPECT_LT(traj.duration(), 0.95 * stopping.duration()) << "no stop at the corners";
  for (std::size_t k = 0; k < traj.t.size(); ++k) {
    EXPECT_LE(OffPath(path, traj.q[k]), deviation + 1e-6) << k;
    for (int j = 0; j < 8; ++j) EXPECT_LE(std::abs(traj.qd[k][j]), vmax[j] * (1 + 1e-6)) << k;
    if (k + 1 < traj.t.size()) {
      const double h = traj.t[k + 1] - traj.t[k];
      for (int j = 0; j < 8; ++j) {
        // The step's own velocity stays within the limit too.
        EXPECT_LE(std::abs(traj.q[k + 1][j] - traj.q[k][j]) / h, vmax[j] * 1.01) << k;
        // Acceleration: 2 % for the finite difference of a profile sampled at dt.
        EXPECT_LE(std::abs(traj.qd[k + 1][j] - traj.qd[k][j]) / h, amax[j] * 1.02) << k << " " << j;
      }
    }
  }
  const std::vector<Eigen::VectorXd> line{Turned(-1.2), Turned(1.2)};
  EXPECT_NEAR(TimeParameterizeAlongPath(line, vmax, amax, deviation, dt).duration(),
              SegmentDuration(line[1] - line[0], vmax, amax), 0.01);
  // Straight back: it stops at the turn.
  const std::vector<Eigen::VectorXd> back{Turned(-1.2), Turned(1.2), Turned(0.0)};
  const Trajectory there_and_back = TimeParameterizeAlongPath(back, vmax, amax, deviation, dt);
  bool rested = false;
  for (std::size_t k = 1; k + 1 < there_and_back.t.size(); ++k)
    rested = rested || (there_and_back.q[k] - back[1]).norm() < 1e-3;
  EXPECT_TRUE(rested) << "reaches the turning point";
  for (std::size_t k = 0; k + 1 < there_and_back.t.size(); ++k) {
    const double h = there_and_back.t[k + 1] - there_and_back.t[k];
    EXPECT_LE(std::abs(there_and_back.qd[k + 1][0] - there_and_back.qd[k][0]) / h, amax[0] * 1.02) << k;
  }
}

// The largest |derivative| / limit of the shared spline through a trajectory's samples,
// over every segment and joint (exact: QuinticRange).
double SplineLoad(const Trajectory& traj, const Eigen::VectorXd& limit, int derivative) {
  double worst = 0;
  for (std::size_t k = 0; k + 1 < traj.t.size(); ++k) {
    for (int j = 0; j < limit.size(); ++j) {
      const SplineKnot a{traj.t[k], traj.q[k][j], traj.qd[k][j], traj.qdd[k][j]};
      const SplineKnot b{traj.t[k + 1], traj.q[k + 1][j], traj.qd[k + 1][j], traj.qdd[k + 1][j]};
      const auto [lo, hi] = QuinticRange(a, b, derivative);
      worst = std::max(worst, std::max(-lo, hi) / limit[j]);
    }
  }
  return worst;
}

// Jerk-limited, both ways of timing, at the agents' sampling (20 ms), the bench's (10 ms)
// and a fine one: the spline the world executes keeps every joint within its velocity, acceleration
// and jerk limits, rests at both ends, stays within a fraction of a milliradian of the
// unsmoothed motion's path, and takes at most the smoothing window (8 ms) and 1 % longer.
// The same paths unsmoothed exceed the jerk limit.
TEST(TrajectoryTest, JerkLimitedOnTheSplineTheWorldExecutes) {
  const Eigen::VectorXd vmax = PandaModel()->velocity(), amax = PandaAccelerations();
  Eigen::VectorXd jmax(8);
  jmax << 7500, 3750, 5000, 6250, 7500, 10000, 10000, std::numeric_limits<double>::infinity();
  std::vector<Eigen::VectorXd> path = ThreeCorners();
  for (auto& q : path) q[7] = 0.04;  // the finger rests at its upper limit throughout
  for (const double dt : {0.002, 0.01, 0.02}) {
    for (const bool along : {false, true}) {
      const auto timed = [&](const Eigen::VectorXd& jerk) {
        return along ? TimeParameterizeAlongPath(path, vmax, amax, 0.05, dt, 1e-3, jerk)
                     : TimeParameterize(path, vmax, amax, dt, jerk);
      };
      const Trajectory smooth = timed(jmax), raw = timed(Eigen::VectorXd());
      const std::string what = fmt::format("{} at {} s", along ? "through" : "stopping", dt);
      EXPECT_LE(SplineLoad(smooth, vmax, 1), 1 + 1e-6) << what;
      EXPECT_LE(SplineLoad(smooth, amax, 2), 1 + 1e-6) << what;
      EXPECT_LE(SplineLoad(smooth, jmax, 3), 1.0) << what;
      // Sampled at 20 ms the unsmoothed spline happens to come near the limit itself.
      if (dt <= 0.01) {
        EXPECT_GT(SplineLoad(raw, jmax, 3), 1.5) << what;
      }
      EXPECT_GT(smooth.duration(), raw.duration()) << what;
      EXPECT_LE(smooth.duration(), 1.01 * (raw.duration() + 0.008)) << what;
      EXPECT_TRUE(smooth.q.back().isApprox(path.back())) << what;
      EXPECT_LT(smooth.qd.back().norm() + smooth.qdd.back().norm(), 1e-9) << what;
      EXPECT_LT(smooth.qd.front().norm() + smooth.qdd.front().norm(), 1e-9) << what;
      // Stopping: on the path but for a fraction of a milliradian near each waypoint.
      // Through: within the corners' deviation.
      double off = 0;
      for (const auto& q : smooth.q) {
        off = std::max(off, OffPath(path, q));
        ASSERT_EQ(q[7], 0.04) << what << ": averaging must not round a resting joint past its limit";
      }
      EXPECT_LT(off, along ? 0.05 + 1e-4 : 1e-4) << what;
    }
  }
}

TEST(TrajectoryTest, StaysWithinLimitsAndPassesEveryWaypoint) {
  const Eigen::VectorXd vmax = PandaModel()->velocity(), amax = PandaAccelerations();
  std::vector<Eigen::VectorXd> path = ThreeCorners();
  const double dt = 0.002;
  const Trajectory traj = TimeParameterize(path, vmax, amax, dt);
  EXPECT_TRUE(traj.q.front().isApprox(path.front()));
  EXPECT_TRUE(traj.q.back().isApprox(path.back()));
  double expected = 0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    expected += SegmentDuration(path[i + 1] - path[i], vmax, amax);
  EXPECT_NEAR(traj.duration(), expected, 1e-9);
  // A 1.5 rad turn of joint 1 alone: ramp 0.145 s at 15 rad/s^2 to 2.175 rad/s.
  EXPECT_NEAR(SegmentDuration(Turned(0.3) - Turned(-1.2), vmax, amax), 1.5 / 2.175 + 2.175 / 15,
              1e-9);
  for (std::size_t k = 0; k < traj.t.size(); ++k) {
    EXPECT_LE((traj.qd[k].cwiseAbs() - vmax).maxCoeff(), 1e-9);
    if (k > 0) {
      const double h = traj.t[k] - traj.t[k - 1];
      ASSERT_GT(h, 0);
      const Eigen::VectorXd acc = (traj.qd[k] - traj.qd[k - 1]) / h;
      EXPECT_LE((acc.cwiseAbs() - amax).maxCoeff(), 1e-6 * amax.maxCoeff() + 1e-9) << k;
    }
  }
  // Every waypoint is a sample where the arm is at rest.
  for (const auto& w : path) {
    bool hit = false;
    for (std::size_t k = 0; k < traj.q.size(); ++k)
      hit |= traj.q[k].isApprox(w, 1e-12) && traj.qd[k].norm() < 1e-12;
    EXPECT_TRUE(hit);
  }
}

}  // namespace
}  // namespace mrtmp::motion::test

namespace mrtmp::motion::test {
namespace {

TEST(PlanLinearTest, ApproachIsAStraightLine) {
  const auto model = PandaModel();
  MotionPlanner planner = Planner({});
  const int tcp = model->LinkIndex("panda_hand_tcp");
  const Eigen::VectorXd start = Ready();
  const Pose from = model->LinkPose(start, tcp);
  Pose to = from;
  to.translation() += Eigen::Vector3d(0.10, 0.05, -0.05);
  const PlanResult r = planner.PlanLinear(start, to);
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.detail;
  ASSERT_GT(r.path.size(), 20u);
  const Eigen::Vector3d a = from.translation(), d = (to.translation() - a).normalized();
  for (const auto& q : r.path) {
    const Pose X = model->LinkPose(q, tcp);
    const Eigen::Vector3d off = X.translation() - a;
    EXPECT_LT((off - off.dot(d) * d).norm(), 1e-3) << "on the line";
    EXPECT_LT(Eigen::AngleAxisd(X.rotation() * from.rotation().transpose()).angle(), 2e-3)
        << "orientation kept";
  }
  EXPECT_LT((model->LinkPose(r.path.back(), tcp).translation() - to.translation()).norm(), 1e-3);
  EXPECT_TRUE(Valid({}, r.path));
}

TEST(PlanLinearTest, BlockedOrUnreachableLinesAreRefused) {
  const auto model = PandaModel();
  const int tcp = model->LinkIndex("panda_hand_tcp");
  const Eigen::VectorXd start = Ready();
  const Pose from = model->LinkPose(start, tcp);
  Pose far = from;
  far.translation().x() += 1.0;  // beyond the arm's reach
  MotionPlanner free = Planner({});
  EXPECT_EQ(free.PlanLinear(start, far).status, PlanStatus::kGoalUnreachable);
  // A plate across the line, 5 cm ahead of the hand.
  const std::vector<Obstacle> plate{
      {"plate", Shape::Box(0.01, 0.3, 0.3),
       MakePose(from.translation() + Eigen::Vector3d(0.05, 0, 0), 0, 0, 0)}};
  MotionPlanner blocked = Planner(plate);
  Pose ahead = from;
  ahead.translation().x() += 0.10;
  const PlanResult r = blocked.PlanLinear(start, ahead);
  EXPECT_EQ(r.status, PlanStatus::kPathInvalid);
  EXPECT_NE(r.detail.find("plate"), std::string::npos) << r.detail;
}

}  // namespace
}  // namespace mrtmp::motion::test

namespace mrtmp::motion::test {
namespace {

TEST_P(PlannerSuite, JointsOffTheChainKeepTheStartsValues) {
  MotionPlanner planner = Planner({});
  Eigen::VectorXd goal = Turned(1.2);
  goal[7] = 0.5;  // a finger value out of range: not planned, so the start's is kept
  const PlanResult r = planner.Plan({Turned(-1.2), goal, std::nullopt, 1.0});
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.detail;
  for (const auto& q : r.path) EXPECT_DOUBLE_EQ(q[7], 0.04);
}

TEST(IkTest, JointsOffTheChainAreNotTouched) {
  const auto model = PandaModel();
  const IkSolver ik(model, "panda_hand_tcp");
  Eigen::VectorXd seed = Ready();
  seed[7] = 0.065;  // a dataset's finger value beyond the real travel
  const IkResult r = ik.Solve(model->LinkPose(Turned(0.5), ik.tip()), seed);
  ASSERT_EQ(r.status, IkStatus::kSolved);
  EXPECT_DOUBLE_EQ(r.q[7], 0.065);
}

}  // namespace
}  // namespace mrtmp::motion::test
