#pragma once

// Whether an arm command may run, checked against the arm as it is: the motion the world
// would execute (the shared quintic spline through the waypoints, joint_spline.h) within
// the joint and velocity limits, starting where the arm is and ending at rest, and
// gripper steps that make sense. Plain logic, no Simbody: the simulation asks it before
// anything moves.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mrtmp/common/arm_command.h"
#include "mrtmp/common/error.h"
#include "mrtmp/common/joint_spline.h"
#include "mrtmp/common/robot_model.h"

namespace mrtmp::world::internal {

/// s below which two simulated times are the same.
inline constexpr double kTimeEpsilon = 1e-9;

/// The arm a command is checked against, at the moment it arrives.
struct CommandedArm {
  std::string id;
  const RobotModel* model = nullptr;
  std::vector<int> arm_q;  ///< the arm's entries of q, in the order of the command's joints
  bool has_gripper = false;
  double max_width = 0;    ///< m the gripper opens
  Eigen::VectorXd joints;  ///< the arm's joints now, arm_q order
};

struct CommandTolerances {
  double limit = 1e-6;     ///< rad or m beyond a joint limit still accepted
  double start = 2e-3;     ///< rad or m between the first waypoint and the arm
  double velocity = 0.01;  ///< share beyond a velocity limit still accepted
};

/// Passes when the command's motion and gripper steps may run; else says why not, naming the
/// waypoint, joint or step. `object_known` tells whether an object id exists.
Check CheckCommand(const ArmCommand& c, const CommandedArm& arm,
                   const CommandTolerances& tolerances,
                   const std::function<bool(const std::string&)>& object_known);

/// Knots through the waypoints of joint j (index into the waypoints' vectors), times
/// shifted by t0. Missing velocities: monotone cubic (Fritsch-Butland) slopes, which
/// never overshoot a waypoint, and rest at both ends. Missing accelerations: the cubic
/// Hermite's (FillAccelerations), so that the motion stays near the cubic through them.
std::vector<SplineKnot> JointKnots(const std::vector<JointWaypoint>& waypoints, int j, double t0);

}  // namespace mrtmp::world::internal
