#pragma once

/// @file
/// One narrow planning API over OMPL (paper sec. 3.4: motion planning with OMPL's
/// RRT-Connect): start, goal (joint vector or tip pose), time budget; returns a status
/// and a path that has been re-checked densely for collisions. Infeasible requests fail
/// fast: an invalid start or goal, or a pose no collision-free IK solution reaches, is
/// reported without planning.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mrtmp/common/error.h"
#include "mrtmp/motion/collision_checker.h"
#include "mrtmp/motion/ik.h"

namespace mrtmp::motion {

struct PlannerOptions {
  /// lean (default): RRT-Connect of our own (two trees, extend and connect, OMPL's range;
  /// the smaller tree grows), with flat trees and a k-d index instead of OMPL's state
  /// allocation, virtual calls and GNAT, which a profile of the MotionBenchMaker problems
  /// shows cost more than the sphere checker's checks. rrtconnect, rrt, bitrrt or
  /// kpiece1: OMPL's, single-threaded ones (the checker is not thread-safe; PRM's solve
  /// runs a thread of its own).
  std::string planner = "lean";
  /// m: while planning, motions are checked at states between which no point of the robot
  /// moves farther than this (RobotModel::MotionRadii). When a path fails the final
  /// re-check (an obstacle thinner than this), the search is repeated with a resolution
  /// four times finer, down to check_resolution.
  double planning_resolution = 0.05;
  /// m: the same bound for the final re-check of every returned path. With a checker
  /// padded by at least half of it, the path is collision-free continuously, not only at
  /// the checked states.
  double check_resolution = 0.002;
  /// Shortcut and vertex-reduction passes on the solution.
  bool simplify = true;
  /// With rrtconnect, a planner made with this seed answers the same sequence of requests
  /// with the same paths (our own generator draws every sample and shortcut). The other
  /// planners also draw from OMPL's own generator.
  std::uint64_t seed = 1;
  IkOptions ik;
  /// Called on the planning thread at the start of every request and at every step of a
  /// search, e.g. to tell a watchdog that planning goes on (see AgentNode's worker
  /// timeout). Empty: none.
  std::function<void()> heartbeat;
};

enum class PlanStatus {
  kSolved,
  kStartInvalid,     ///< the start is out of limits or in collision
  kGoalInvalid,      ///< the goal joint vector is out of limits or in collision
  kGoalUnreachable,  ///< no collision-free IK solution for the goal pose
  kTimedOut,         ///< no path within the time budget
  kPathInvalid,      ///< a path was found but failed the dense re-check (never handed out)
};

const char* PlanStatusName(PlanStatus status);

struct PlanRequest {
  Eigen::VectorXd start;                ///< every joint; those off the chain stay fixed
  std::optional<Eigen::VectorXd> goal;  ///< a joint goal ...
  std::optional<Pose> goal_pose;        ///< ... or the tip's pose in the robot's base frame
  /// s for planning: checks, IK, searches (not simplification or re-checks)
  double time_budget = 1.0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kTimedOut;
  std::vector<Eigen::VectorXd> path;  ///< start to goal (kSolved)
  std::string detail;                 ///< why it failed, with what collides
  double planning_s = 0;              ///< IK and search (all attempts)
  double simplify_s = 0;
  double check_s = 0;   ///< the dense re-check
  bool direct = false;  ///< the straight segment was valid: no search needed
};

/// Not thread-safe: one planner per thread (checkers clone).
class MotionPlanner {
 public:
  /// Plans the chain from the root to `tip_link`, with `checker` as the only judge of
  /// validity. Throws ConfigError for an unknown planner name.
  MotionPlanner(std::shared_ptr<const RobotModel> model, std::unique_ptr<CollisionChecker> checker,
                const std::string& tip_link, PlannerOptions options = {});
  ~MotionPlanner();

  PlanResult Plan(const PlanRequest& request);

  /// A straight-line motion of the tip (position along a line, orientation by slerp) from
  /// its pose at `start` to `target` (in the robot's base frame), as grasp approaches,
  /// lifts and retreats need: IK at every `step` metres seeded from the previous state,
  /// refused when the joints would jump (more than `max_joint_jump` rad between steps),
  /// every segment re-checked like Plan's paths. kGoalUnreachable when the line leaves the
  /// reachable set, kTimedOut never.
  PlanResult PlanLinear(const Eigen::VectorXd& start, const Pose& target, double step = 0.005,
                        double max_joint_jump = 0.2);

  CollisionChecker& checker() { return *checker_; }
  const IkSolver& ik() const { return ik_; }

 private:
  void Simplify(std::vector<Eigen::VectorXd>& path, double resolution, std::uint64_t seed);
  /// The lean RRT-Connect from start to goal within `budget` seconds: the path, or empty.
  std::vector<Eigen::VectorXd> LeanRrtConnect(const Eigen::VectorXd& start,
                                              const Eigen::VectorXd& goal, double resolution,
                                              std::uint64_t seed, double budget);
  Check CheckStart(const Eigen::VectorXd& start) const;
  /// Passes a path that passes the dense re-check, else says why not, with the colliding
  /// pair.
  Check CheckPath(const std::vector<Eigen::VectorXd>& path) const;

  struct Impl;
  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<CollisionChecker> checker_;
  IkSolver ik_;
  PlannerOptions options_;
  std::unique_ptr<Impl> impl_;
  std::uint64_t plans_ = 0;
};

}  // namespace mrtmp::motion
