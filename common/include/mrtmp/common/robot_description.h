#pragma once

/// @file
/// A robot read from its URDF (urdfdom). Nothing about a particular arm is
/// hard-coded: another arm is another file.

#include <memory>
#include <string>
#include <vector>

#include <urdf_model/model.h>

#include "mrtmp/common/geometry.h"

namespace mrtmp {

/// One actuated joint.
struct ActuatedJoint {
  enum class Type { kRevolute, kContinuous, kPrismatic };
  std::string name;
  Type type = Type::kRevolute;
  std::string parent_link;
  std::string child_link;
  double lower = 0;     ///< rad or m (continuous: -inf)
  double upper = 0;     ///< rad or m (continuous: +inf)
  double velocity = 0;  ///< rad/s or m/s
  double effort = 0;
  /// Prismatic joints that mimic this one, with their multipliers (e.g. the Panda's
  /// second finger follows the first with multiplier 1).
  std::vector<double> mimic_multipliers;
};

/// A robot description parsed from URDF.
struct RobotDescription {
  std::string name;
  std::string source;     ///< file it came from
  std::string urdf_text;  ///< the URDF as read
  /// Actuated, non-mimic joints in depth-first order from the root link (siblings in
  /// urdfdom's order, by joint name). This is the order of every joint vector.
  std::vector<ActuatedJoint> joints;
  std::shared_ptr<const urdf::ModelInterface> model;

  /// Index of a joint in `joints`, or -1.
  int JointIndex(const std::string& name) const;
};

/// The gripper opening (m) of a joint vector: the sum of every prismatic joint's travel,
/// mimic joints included. 0 for a robot without prismatic joints.
double GripperOpening(const RobotDescription& robot, const std::vector<double>& q);

/// Limits URDF cannot carry, per joint (same order as RobotDescription::joints).
struct DynamicLimits {
  std::vector<double> max_acceleration;
  /// Infinite for a joint the file gives none; empty when it gives none for any joint.
  std::vector<double> max_jerk;
};

/// The limits from the YAML file beside a URDF (X.urdf -> X.limits.yaml, see
/// deploy/robots/panda.limits.yaml): `max_acceleration` for every joint, `max_jerk` where
/// known. Throws ConfigError naming the file and the joint when one is
/// missing or not positive.
DynamicLimits LoadDynamicLimits(const std::string& yaml_path, const RobotDescription& robot);

/// The limits file beside a URDF path.
std::string AccelerationLimitsPath(const std::string& urdf_path);

/// Parses URDF text; throws ConfigError naming `source` when it is not a valid robot.
RobotDescription ParseRobotDescription(const std::string& urdf_text, const std::string& source);

/// Reads and parses a URDF file; throws ConfigError naming it.
RobotDescription LoadRobotDescription(const std::string& path);

}  // namespace mrtmp
