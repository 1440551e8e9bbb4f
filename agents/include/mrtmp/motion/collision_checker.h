#pragma once

/// @file
/// The swap point between motion planning and collision checking (one small interface,
/// as OMPL's StateValidityChecker): is this state valid, is this motion valid, what does
/// this state collide with. Implementations: JointLimitChecker (trivial, below) and
/// FclChecker (exact geometry, fcl_checker.h). Every implementation that models
/// obstacles must pass the suite in test/motion/collision_checker_suite.h.
///
/// Thread safety: a checker keeps scratch state; one thread uses one checker. Clone()
/// gives an independent one for another thread.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mrtmp/common/robot_model.h"
#include "mrtmp/common/scene.h"

namespace mrtmp::motion {

/// Two bodies in contact: "<link>" of the robot, an obstacle id, or "<robot>/<link>".
struct CollisionPair {
  std::string a;
  std::string b;
  double depth = 0;  ///< penetration (m), when the checker computes it
};

class CollisionChecker {
 public:
  virtual ~CollisionChecker() = default;

  /// Entries of a joint vector (RobotModel::num_q()).
  virtual int num_q() const = 0;

  /// True when q is finite, within the joint limits and collision-free.
  virtual bool IsStateValid(const Eigen::VectorXd& q) const = 0;

  /// True when every state of the straight segment q0 -> q1 is valid, checking states at
  /// most `max_step` apart in every joint (rad or m), both ends included. The default
  /// samples the segment coarse-to-fine, so that a collision is usually found early.
  virtual bool IsMotionValid(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                             double max_step) const;

  /// Why q is invalid: the pairs in contact (empty when it is collision-free).
  virtual std::vector<CollisionPair> Collisions(const Eigen::VectorXd& q) const = 0;

  /// For each entry of q, a bound of how far (m) any point this checker moves (the
  /// robot's geometry and what it holds) per unit change of that entry; see
  /// RobotModel::MotionRadii.
  virtual Eigen::VectorXd MotionRadii() const = 0;

  /// IsMotionValid with states checked so that no point moves more than `resolution`
  /// metres between them.
  bool IsMotionValidWithin(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double resolution) const;

  /// The first invalid state of the segment, walking from q0 at that resolution, or
  /// nullopt. Slower than IsMotionValid: for reporting why a motion fails.
  std::optional<Eigen::VectorXd> FirstInvalidState(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                                                   double resolution) const;

  /// Why q is invalid, as text: the pairs in contact, "out of limits", or "valid".
  std::string Explain(const Eigen::VectorXd& q) const;

  /// An independent copy, for another thread.
  virtual std::unique_ptr<CollisionChecker> Clone() const = 0;

  /// States checked so far by this checker (for benchmarks).
  long long checks() const { return checks_; }

 protected:
  mutable long long checks_ = 0;
};

/// A static obstacle in the world frame W.
struct Obstacle {
  std::string id;
  Shape shape;
  Pose X_WO = Pose::Identity();
};

/// A checker of one robot in a world that changes between queries: what the hand holds,
/// where the other arms are, the static obstacles. Implementations: FclChecker (exact)
/// and SphereChecker (fast). Thread safety as CollisionChecker's.
class WorldChecker : public CollisionChecker {
 public:
  /// Attaches a held object to `link` (pose X_LO in the link frame); contact with the
  /// links in `touching` (e.g. hand and fingers) is allowed. Throws std::invalid_argument
  /// for an unknown link.
  virtual void Attach(const std::string& id, const Shape& shape, const std::string& link,
                      const Pose& X_LO, const std::vector<std::string>& touching) = 0;
  virtual void Detach(const std::string& id) = 0;
  /// Adds (or moves) another arm, frozen at q, as obstacles named "<name>/<link>".
  virtual void AddRobotObstacle(const std::string& name, const RobotModel& model,
                                const Pose& X_WB, const Eigen::VectorXd& q) = 0;
  /// Replaces the static obstacles (other arms stay).
  virtual void SetObstacles(std::vector<Obstacle> obstacles) = 0;
  /// When false, joint limits are not checked; collisions still are.
  virtual void set_check_limits(bool check) = 0;
  /// An independent copy, with its world.
  virtual std::unique_ptr<WorldChecker> CloneWorld() const = 0;
};

/// The joint step (rad or m, in the joint that moves most) that keeps every point within
/// `resolution` metres of where it was at the previous checked state, on the straight
/// segment a -> b, given the motion radii of the points (CollisionChecker::MotionRadii).
double JointStepFor(const Eigen::VectorXd& radii, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                    double resolution);

/// Grows `radii` (RobotModel::MotionRadii) for something held by `link` that reaches
/// `extent` metres from the link's origin: its points are as far from each joint above
/// the link as the link's origin (bounded by the offsets in between) plus that extent.
void GrowMotionRadii(const RobotModel& model, int link, double extent, Eigen::VectorXd& radii);

/// The number of steps of at most `max_step` (in every joint) from a to b, at least 1.
int StepsFor(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double max_step);

/// Joint limits only: a stand-in where obstacles do not matter, and the model for a
/// minimal implementation.
class JointLimitChecker : public CollisionChecker {
 public:
  explicit JointLimitChecker(std::shared_ptr<const RobotModel> model) : model_(std::move(model)) {}
  int num_q() const override { return model_->num_q(); }
  bool IsStateValid(const Eigen::VectorXd& q) const override {
    ++checks_;
    return model_->WithinLimits(q);
  }
  std::vector<CollisionPair> Collisions(const Eigen::VectorXd&) const override { return {}; }
  Eigen::VectorXd MotionRadii() const override { return model_->MotionRadii(); }
  std::unique_ptr<CollisionChecker> Clone() const override {
    return std::make_unique<JointLimitChecker>(model_);
  }

 private:
  std::shared_ptr<const RobotModel> model_;
};

}  // namespace mrtmp::motion
