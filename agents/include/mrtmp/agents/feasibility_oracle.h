#pragma once

/// @file
/// The feasibility oracle: can a target be picked and delivered at all, whatever the
/// clutter? For each (robot, target) every other movable object is taken off the table
/// (tables, fixtures, safe regions, objects already set down in them, and the other arms
/// at their initial joints stay), and the robot's own MotionLayer, with the grasp set, IK
/// and planner the agents use, plans the pick from the arm's initial joints and then the
/// delivery into a safe-region slot. A target that no robot can pick and deliver so is
/// beyond any clearing (paper sec. 3.1: only what is reachable is allocated); one that
/// some robot can is what a run must pick, unless the clutter itself makes that
/// physically impossible.
///
/// Nothing here knows about DDS; `mrtmp scene check --reach` and the clutter benchmark
/// call it.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mrtmp/agents/motion_layer.h"
#include "mrtmp/common/scene.h"

namespace mrtmp::agents {

/// One robot's answer for one target.
struct ReachVerdict {
  std::string robot;
  std::string target;
  bool feasible = false;
  /// Why not, prefixed with the stage that failed ("pick: ...", "place: ...").
  std::string reason;
  double angle = 0;  ///< the grasp angle of the pick (feasible)
  std::string slot;  ///< the slot it is delivered to (feasible)
  int plans = 0;     ///< motion-planning queries made
  double planning_s = 0;
};

/// Every robot's answer for one target.
struct TargetReach {
  std::string target;
  bool feasible = false;              ///< some robot can pick and deliver it
  std::vector<ReachVerdict> robots;   ///< in the scene's robot order
  std::string reason;                 ///< when no robot can: each robot's reason
};

/// The acceleration and jerk limits of a robot's arm, from its robot YAML
/// (RobotConfig::limits); throws ConfigError naming the URDF when it has none.
ArmDynamics ArmDynamicLimits(const RobotModel& model);

/// Thread-compatible: Check is not const (each robot's MotionLayer keeps its query
/// cache); one oracle per thread.
class FeasibilityOracle {
 public:
  /// Loads every robot's description of `scene` (resolved as the agents resolve it).
  /// Throws ConfigError for a robot description that does not load.
  explicit FeasibilityOracle(const Scene& scene, MotionLayerOptions options = {});
  ~FeasibilityOracle();

  /// Whether `robot` can pick `object` (any object of the scene, not only a target) with
  /// every other movable object removed, and deliver it to a safe-region slot.
  ReachVerdict Check(const std::string& robot, const std::string& object);

  /// Every robot's verdict for `object`.
  TargetReach CheckTarget(const std::string& object);

  /// CheckTarget for each of the scene's targets, in order.
  std::vector<TargetReach> CheckTargets();

  const Scene& scene() const { return scene_; }

 private:
  // The scene with only `object` left of the movable objects on the tables.
  WorldSnapshot Alone(const std::string& object) const;

  Scene scene_;
  std::map<std::string, std::shared_ptr<const RobotModel>> models_;
  std::map<std::string, std::unique_ptr<MotionLayer>> layers_;
};

}  // namespace mrtmp::agents
