#pragma once

/// @file
/// Inverse kinematics of a serial chain of a RobotModel. A chain of the Franka arm's layout is
/// solved in closed form (SevenJointIk), sweeping the last joint, its free parameter; any other
/// chain by damped least squares on the full pose error, joint limits respected by
/// clamping, restarts from seeded random configurations. Targets beyond the chain's reach
/// fail at once.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mrtmp/common/robot_model.h"
#include "mrtmp/motion/seven_joint_ik.h"

namespace mrtmp::motion {

struct IkOptions {
  int max_iterations = 150;             ///< per attempt
  /// The seed, then seeded random restarts (with a closed form: the seed alone, then the
  /// sweep).
  int attempts = 10;
  double position_tolerance = 1e-4;     ///< m
  double orientation_tolerance = 1e-3;  ///< rad
  std::uint64_t seed = 1;
  /// Solve in closed form where the chain has one (SevenJointIk); false: damped least squares.
  bool closed_form = true;
  /// Closed form: values of the free joint swept over its range, besides the seed's own
  /// and both ends. Each gives at most 8 exact solutions. A pose reached only in a
  /// sliver of the free joint's range narrower than the step, bounded by the arm's reach
  /// rather than a joint limit, is missed (about 1 random configuration in 20 000 at 96).
  int free_samples = 96;
};

enum class IkStatus {
  kSolved,
  kOutOfReach,  ///< farther than the chain can reach: rejected without iterating
  kNoSolution,  ///< every attempt ended without a solution within the limits (or accepted)
};

const char* IkStatusName(IkStatus status);

struct IkResult {
  IkStatus status = IkStatus::kNoSolution;
  Eigen::VectorXd q;   ///< the solution (kSolved), else the best attempt
  /// Seeds tried (closed form: the seed, plus the values of the free joint swept).
  int attempts = 0;
  /// Steps taken (closed form: the seed's steps, plus the exact solutions looked at).
  int iterations = 0;
  double position_error = 0;
  double orientation_error = 0;
};

/// Thread safety: Solve is const and keeps no state; one solver may serve several threads.
class IkSolver {
 public:
  /// Moves the joints of the chain from the root to `tip_link`. Throws
  /// std::invalid_argument when the link does not exist.
  IkSolver(std::shared_ptr<const RobotModel> model, const std::string& tip_link);

  /// A joint vector that puts the tip at X_BT (in the root frame B). Joints off the
  /// chain keep the seed's values. `accept` (optional) may refuse a solution, e.g. one in
  /// collision; the search then goes on with the next attempt. With a closed form, the
  /// first attempt is the seed's, by damped least squares (a seed next to a solution gets
  /// that one); then, instead of random restarts, the closed form's sweep (none with
  /// free_samples 0): at each value of the free joint, the seed's first and then ever
  /// farther ones, the solutions nearest the seed first.
  IkResult Solve(const Pose& X_BT, const Eigen::VectorXd& seed, const IkOptions& options = {},
                 const std::function<bool(const Eigen::VectorXd&)>& accept = {}) const;

  /// Seeds spread over the arm's redundancy and its branches, `start` first: the last
  /// joint of a chain of more than six (the redundant one an analytical 7-DOF solver
  /// takes as its free parameter) at `spread` values across its range; the elbow (the
  /// chain's middle joint) and the wrist (its last but one) mirrored about the middle of
  /// their ranges, alone and together; then seeded random vectors within the limits.
  /// `count` seeds in all. Deterministic.
  std::vector<Eigen::VectorXd> BranchSeeds(const Eigen::VectorXd& start, int count, int spread = 3,
                                           std::uint64_t seed = 1) const;

  /// Up to `max_solutions` accepted solutions for X_BT, each at least `min_distance`
  /// (rad, largest joint difference) from the others, found as ForEachSolution finds them
  /// (without a closed form, one attempt per seed of BranchSeeds(start, seeds)): solutions
  /// on several branches of the arm, so that a grasp pose whose first solution is blocked
  /// on its way still has others. In the order found (the start's own branch first).
  std::vector<Eigen::VectorXd> Solutions(
      const Pose& X_BT, const Eigen::VectorXd& start, int max_solutions, int seeds = 12,
      const std::function<bool(const Eigen::VectorXd&)>& accept = {}, double min_distance = 0.3,
      const IkOptions& options = {}) const;
  /// The same solutions, found lazily: `visit` gets each as it is found and returns
  /// false to stop the search (so a caller whose first branch works solves no more).
  /// `also` are seeds tried right after `start` (e.g. the arm's home, from wherever it
  /// is now). Returns how many were visited. In closed form, the exact solution nearest
  /// each of these seeds (at its own value of the free joint) comes first, then every
  /// solution of the sweep of IkOptions::free_samples values; when none is accepted,
  /// damped least squares from up to 3 near misses (SevenJointIk::NearMiss) the predicate
  /// accepts, for poses reached only with a joint at its limit or in a sliver of the
  /// free joint's range between two samples.
  int ForEachSolution(const Pose& X_BT, const Eigen::VectorXd& start, int seeds,
                      const std::function<bool(const Eigen::VectorXd&)>& accept,
                      double min_distance, const IkOptions& options,
                      const std::function<bool(const Eigen::VectorXd&)>& visit,
                      const std::vector<Eigen::VectorXd>& also = {}) const;

  /// Entries of q the chain moves, root first.
  const std::vector<int>& chain_joints() const { return joints_; }
  /// True when the chain has a closed form (IkOptions::closed_form uses it).
  bool has_closed_form() const { return closed_form_ != nullptr; }
  int tip() const { return tip_; }
  /// Upper bound of the distance between the first moving joint's origin and the tip.
  double reach() const { return reach_; }

 private:
  bool WithinReach(const Pose& X_BT, const Eigen::VectorXd& seed) const;
  /// The closed form's candidates for X_BT, in the order Solve tries them: the seed's value
  /// of the free joint (when `seed_value`), then values outwards from it on both sides in
  /// steps of 1 / `free_samples` of its range, then both ends of the range (0: neither),
  /// at each value the solutions nearest `seed` first. `visit` returns false to stop.
  /// Returns the values looked at.
  int ClosedFormCandidates(const Pose& X_BT, const Eigen::VectorXd& seed, int free_samples,
                           bool seed_value,
                           const std::function<bool(const Eigen::VectorXd&)>& visit,
                           std::vector<SevenJointIk::NearMiss>* near = nullptr) const;

  std::shared_ptr<const RobotModel> model_;
  std::shared_ptr<const SevenJointIk> closed_form_;
  int tip_ = -1;
  std::vector<int> joints_;
  int first_joint_ = -1;  ///< index into model joints of the first moving joint
  double reach_ = 0;
};

}  // namespace mrtmp::motion
