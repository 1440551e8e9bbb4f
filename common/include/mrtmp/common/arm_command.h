#pragma once

/// @file
/// What an agent asks of its arm, as the world executes it: timed waypoints, the knots of
/// the shared spline (joint_spline.h), and gripper steps; and what the world answers: the
/// command's result and the contacts it forbids. The messages (msg::TrajectoryCommand,
/// msg::ExecutionResult, msg::CollisionEvent) are made and read by mrtmp::wire
/// (wire/execution.h).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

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

enum class ExecStatus { kDone, kRejected, kAborted };
/// "done", "rejected", "aborted".
const char* ExecStatusName(ExecStatus status);

/// A contact the world forbids: an arm (or what it holds) touching an object it does not
/// hold, another arm, the table or a fixture. One event per contact episode, with its
/// deepest penetration.
struct ContactEvent {
  std::string robot_id;
  std::uint64_t request_id = 0;  ///< the command the arm was executing, 0 when idle
  std::string body_a;            ///< "<robot>/<link>" or the held object's id
  std::string body_b;  ///< "<robot>/<link>", an object id, a table id ("table") or a fixture id
  double time = 0;     ///< s of simulated time when it began
  double depth = 0;    ///< m, deepest penetration
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
};

/// The world's answer to one ArmCommand.
struct ExecResult {
  std::string robot_id;
  std::uint64_t epoch = 0;
  std::uint64_t request_id = 0;
  ExecStatus status = ExecStatus::kDone;
  std::string reason;         ///< why it was rejected or aborted
  double execution_time = 0;  ///< s of simulated time
  std::vector<ContactEvent> contacts;
  std::uint64_t world_version = 0;
};

}  // namespace mrtmp
