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
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mrtmp/common/robot_model.h"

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

  /// An independent copy, for another thread.
  virtual std::unique_ptr<CollisionChecker> Clone() const = 0;

  /// States checked so far by this checker (for benchmarks).
  long long checks() const { return checks_; }

 protected:
  mutable long long checks_ = 0;
};

/// The joint step (rad or m, in the joint that moves most) that keeps every point of the
/// robot within `resolution` metres of where it was at the previous checked state, on
/// the straight segment a -> b (from RobotModel::MotionRadii). For IsMotionValid.
double JointStepFor(const RobotModel& model, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double resolution);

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
  std::unique_ptr<CollisionChecker> Clone() const override {
    return std::make_unique<JointLimitChecker>(model_);
  }

 private:
  std::shared_ptr<const RobotModel> model_;
};

}  // namespace mrtmp::motion
