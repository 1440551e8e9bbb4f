#pragma once

/// @file
/// Exact collision checking: the robot's URDF collision primitives (padded; capsules
/// written as cylinder and spheres merged back into capsules) against static obstacles,
/// held objects attached to a link, other arms frozen at their current state, and
/// self-collision minus an allowed set. Bounding boxes cull the pairs; the exact tests
/// of primitives.h decide the common pairs, FCL's GJK the others (box-cylinder) and
/// reports penetration depths.

#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "mrtmp/common/scene.h"
#include "mrtmp/motion/collision_checker.h"

namespace mrtmp::motion {

/// The table, the objects and the fixtures of a scene as obstacles.
std::vector<Obstacle> SceneObstacles(const Scene& scene);

/// Link pairs whose contact is never a collision (by link index, smaller first).
class AllowedCollisions {
 public:
  /// Adjacent links (through links without geometry), links moved relative to each other
  /// by one coordinate only (a gripper's fingers), pairs in contact in nearly every
  /// sampled configuration (touching by construction; seeded, so always the same set),
  /// and the pairs the robot's SRDF disables: the union.
  /// `padding` as the checker will use it (pairs always within it of touching count).
  static AllowedCollisions Default(const RobotModel& model, double padding = 0.0);
  /// The pairs by link name, for reports.
  std::vector<std::pair<std::string, std::string>> Names(const RobotModel& model) const;
  void Allow(int a, int b) { pairs_.insert(std::minmax(a, b)); }
  /// Allows by link name; returns false when a name is unknown.
  bool Allow(const RobotModel& model, const std::string& a, const std::string& b);
  bool Allowed(int a, int b) const { return pairs_.count(std::minmax(a, b)) > 0; }
  std::size_t size() const { return pairs_.size(); }

 private:
  std::set<std::pair<int, int>> pairs_;
};

struct FclCheckerOptions {
  /// m added around every robot primitive (and held object): margin for the discrete
  /// checks of a motion.
  double padding = 0.0;
  bool self_collision = true;
};

class FclChecker : public WorldChecker {
 public:
  /// The robot based at X_WB among `obstacles`. `allowed` defaults to
  /// AllowedCollisions::Default(*model).
  FclChecker(std::shared_ptr<const RobotModel> model, const Pose& X_WB, std::vector<Obstacle> obstacles,
             FclCheckerOptions options = {}, const AllowedCollisions* allowed = nullptr);
  ~FclChecker() override;
  FclChecker(const FclChecker& other);
  FclChecker& operator=(const FclChecker&) = delete;

  int num_q() const override;
  bool IsStateValid(const Eigen::VectorXd& q) const override;
  std::vector<CollisionPair> Collisions(const Eigen::VectorXd& q) const override;
  /// The robot's radii, grown by what it holds.
  Eigen::VectorXd MotionRadii() const override;
  std::unique_ptr<CollisionChecker> Clone() const override;

  // The world (WorldChecker's): held objects, other arms as their primitives, obstacles.
  void Attach(const std::string& id, const Shape& shape, const std::string& link, const Pose& X_LO,
              const std::vector<std::string>& touching) override;
  void Detach(const std::string& id) override;
  void AddRobotObstacle(const std::string& name, const RobotModel& model, const Pose& X_WB,
                        const Eigen::VectorXd& q) override;
  void SetObstacles(std::vector<Obstacle> obstacles) override;
  void set_check_limits(bool check) override { check_limits_ = check; }
  std::unique_ptr<WorldChecker> CloneWorld() const override {
    return std::make_unique<FclChecker>(*this);
  }

  const AllowedCollisions& allowed() const { return allowed_; }

  /// Every robot and held primitive's pose in W at q, by link (or object) name.
  std::vector<std::pair<std::string, Pose>> PlacedPrimitives(const Eigen::VectorXd& q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::shared_ptr<const RobotModel> model_;
  AllowedCollisions allowed_;
  bool check_limits_ = true;
};

}  // namespace mrtmp::motion
