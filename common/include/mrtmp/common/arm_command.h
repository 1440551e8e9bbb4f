#pragma once

/// @file
/// What an agent asks of its arm, as the world executes it: timed waypoints, the knots of
/// the shared spline (joint_spline.h), and gripper steps. The message
/// (msg::TrajectoryCommand) is made and read by mrtmp::wire (wire/execution.h).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mrtmp {

/// One waypoint of a joint trajectory; time from the start of the command.
struct JointWaypoint {
  double time = 0;
  Eigen::VectorXd q;   ///< the arm's joints (not the gripper's), in `joint_names` order
  Eigen::VectorXd qd;  ///< empty: the world chooses monotone cubic velocities
  /// Empty: the world takes the cubic Hermite's (FillAccelerations in joint_spline.h).
  /// Given only with velocities. Between waypoints each joint follows the quintic
  /// through both ends' positions, velocities and accelerations.
  Eigen::VectorXd qdd;
};

struct GripperStep {
  double time = 0;  ///< from the start of the command
  bool close = false;
  double width = 0;       ///< m, target opening
  std::string object_id;  ///< CLOSE: the object expected between the fingers (may be empty)
};

struct ArmCommand {
  std::string robot_id;
  std::uint64_t epoch = 0;       ///< the agent's; the world refuses stale ones
  std::uint64_t request_id = 0;  ///< unique per (robot, epoch), increasing
  std::uint64_t world_version = 0;  ///< the world version the plan was made against
  std::vector<std::string> joint_names;
  std::vector<JointWaypoint> waypoints;
  std::vector<GripperStep> gripper;
};

}  // namespace mrtmp
