#pragma once

// Internal to mrtmp::world: the exact contact test of the simulation. It checks the
// URDF collision elements of every arm, the objects' boxes and cylinders, the table and
// the fixtures with FCL, after a cheap bounding-sphere test.

#include <memory>
#include <string>
#include <vector>

#include "mrtmp/common/robot_model.h"
#include "mrtmp/common/scene.h"

namespace mrtmp::world::internal {

/// One arm as the monitor sees it at an instant.
struct MonitoredArm {
  const std::vector<Pose>* X_WL = nullptr;  ///< every link, world frame
  int held = -1;                            ///< object index it holds, or -1
  /// Objects this arm may touch right now (closing on it, just released it).
  std::vector<int> exempt;
  /// m the held object already stood in the table when it was grasped (the contact model
  /// rests a lying cylinder on its rims, deeper than its geometry): only deeper counts.
  double held_sink = 0;
};

/// A touch between two bodies: `arm` is the arm to which it counts; `other_arm` is the
/// second arm of an arm-arm (or held-object-arm) touch, else -1.
struct Touch {
  int arm = -1;
  int other_arm = -1;
  int object = -1;  ///< the object of an arm-object touch, else -1
  std::string body_a;
  std::string body_b;
  double depth = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
};

class ContactMonitor {
 public:
  ContactMonitor(const Scene& scene, const std::vector<const RobotModel*>& models,
                 std::vector<std::string> robot_ids);
  ~ContactMonitor();

  /// Every touch between the arms (and what they hold) and anything else, at most one per
  /// pair of bodies. `X_WO` are all objects' poses; `ignore` marks objects out of play.
  /// A held object counts as touching the table only deeper than `held_table_depth`.
  std::vector<Touch> Check(const std::vector<MonitoredArm>& arms, const std::vector<Pose>& X_WO,
                           const std::vector<bool>& ignore, double held_table_depth) const;

  /// True when any element of arm `arm` (links at X_WL) touches object `o` at X_WO.
  bool ArmTouchesObject(int arm, const std::vector<Pose>& X_WL, int o, const Pose& X_WO) const;

  /// True when the exact shape of object `o` at X_WO overlaps a box (full sides `size`)
  /// at X_WBox.
  bool ObjectOverlapsBox(int o, const Pose& X_WO, const Eigen::Vector3d& size,
                         const Pose& X_WBox) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Width (m) of a shape at X_WO along the unit direction u_W.
double ShapeWidthAlong(const Shape& shape, const Pose& X_WO, const Eigen::Vector3d& u_W);
/// Radius of a sphere about the shape's centre that contains it.
double BoundingRadius(const Shape& shape);

}  // namespace mrtmp::world::internal
