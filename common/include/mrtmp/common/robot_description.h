#pragma once

/// @file
/// A robot read from its URDF (urdfdom), with the SRDF and the robot YAML beside it. Nothing
/// about a particular arm is hard-coded: another arm is other files.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <urdf_model/model.h>

#include "mrtmp/common/geometry.h"
#include "mrtmp/common/srdf.h"

namespace mrtmp {

class YamlField;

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
  /// Prismatic joints that mimic this one, with their multipliers (e.g. a gripper's
  /// second finger following the first with multiplier 1).
  std::vector<double> mimic_multipliers;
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

/// The robot YAML beside a URDF (X.urdf -> X.yaml, see deploy/robots/): what
/// neither the URDF nor the SRDF says about the arm and its hand.
struct RobotConfig {
  std::string source;      ///< file it came from
  std::string tool_frame;  ///< the link whose frame grasps are planned for (the TCP)
  /// The link the fingers hang from, whose geometry is the palm a grasp keeps clear of
  /// the object.
  std::string hand_link;
  /// The gripper's actuated joints (their mimic joints follow) and the opening, the sum
  /// of every finger's travel (GripperOpening), it opens to and closes to.
  std::vector<std::string> gripper_joints;
  double open_width = 0;
  double closed_width = 0;
  /// The grasp families the hand supports: "side", "top", "lying" (motion::GraspFamily).
  std::vector<std::string> grasp_families;
  /// The pose the arm starts in unless a scene says otherwise, per actuated joint
  /// (RobotDescription::joints order), within the joint limits.
  std::vector<double> ready;
  DynamicLimits limits;
};

/// A robot: its URDF, and the SRDF and robot YAML beside it when there.
struct RobotDescription {
  std::string name;
  std::string source;     ///< file it came from
  std::string urdf_text;  ///< the URDF as read
  /// Actuated, non-mimic joints in depth-first order from the root link (siblings in
  /// urdfdom's order, by joint name). This is the order of every joint vector.
  std::vector<ActuatedJoint> joints;
  std::shared_ptr<const urdf::ModelInterface> model;
  std::optional<Srdf> srdf;           ///< X.srdf beside X.urdf
  std::optional<RobotConfig> config;  ///< X.yaml beside X.urdf
  std::string srdf_text;              ///< the SRDF as read (empty: none)
  std::string config_text;            ///< the robot YAML as read (empty: none)

  /// Index of a joint in `joints`, or -1.
  int JointIndex(const std::string& name) const;
  /// The robot YAML; throws ConfigError naming the URDF when there is none beside it.
  const RobotConfig& Config() const;
};

/// The limits of a robot YAML's `limits` map: `max_acceleration` for every joint,
/// `max_jerk` where known. Throws ConfigError naming the file and the joint when one is
/// missing or not positive.
DynamicLimits ReadDynamicLimits(const YamlField& limits, const RobotDescription& robot);

/// Reads a robot YAML for `robot`. Throws ConfigError naming the file, the field and the
/// value: an unknown key, a link or joint the URDF does not have, a gripper joint that is
/// not prismatic, widths outside [0, the fingers' travel] or open not above closed, a
/// grasp family other than side, top and lying, a ready pose missing a joint or beyond
/// its limits, a joint without its limits.
RobotConfig ParseRobotConfig(const std::string& text, const std::string& source,
                             const RobotDescription& robot);
RobotConfig LoadRobotConfig(const std::string& path, const RobotDescription& robot);

/// Adds an SRDF and a robot YAML, as texts (either empty: none), to a robot parsed from its
/// URDF: an agent gets all three from the world. The SRDF is checked against the URDF.
/// Throws ConfigError naming the source at fault.
void AddSemantics(RobotDescription& robot, const std::string& srdf_text,
                  const std::string& srdf_source, const std::string& config_text,
                  const std::string& config_source);

/// The robot YAML and the SRDF beside a URDF path: X.urdf -> X.yaml, X.srdf.
std::string RobotConfigPath(const std::string& urdf_path);
std::string SrdfPath(const std::string& urdf_path);

/// Parses URDF text; throws ConfigError naming `source` when it is not a valid robot.
/// Neither SRDF nor robot YAML is read.
RobotDescription ParseRobotDescription(const std::string& urdf_text, const std::string& source);

/// Reads and parses a URDF file, and the SRDF (checked against the URDF) and robot YAML
/// beside it where they exist; throws ConfigError naming the file at fault.
RobotDescription LoadRobotDescription(const std::string& path);

}  // namespace mrtmp
