#pragma once

/// @file
/// Time parameterisation of a joint-space path within velocity, acceleration and
/// (optionally) jerk limits. A Trajectory's samples are the knots of the shared quintic
/// spline (common's joint_spline.h) the world executes.
///
/// Jerk: the time-optimal motion (bang-bang in acceleration) is averaged over a sliding
/// window of T = max_j 2 a_j / (0.5 j_j) (8 ms for the default robot). An average of a motion
/// within the velocity and acceleration limits stays within them, its jerk is at most 2 a / T = 0.5
/// j, it ends T later, and it leaves the path by at most a T^2 / 8 (0.12 mrad for the default
/// robot). The spline's segments are then checked against the full limits exactly: split where one
/// is exceeded by more than 1 %, and the whole trajectory slowed by what remains (about 1 %), so
/// the spline keeps every limit.

#include <vector>

#include <Eigen/Core>

namespace mrtmp::motion {

struct Trajectory {
  std::vector<double> t;                  ///< s from the start, increasing
  std::vector<Eigen::VectorXd> q;         ///< positions
  std::vector<Eigen::VectorXd> qd;        ///< velocities
  std::vector<Eigen::VectorXd> qdd;       ///< accelerations
  double duration() const { return t.empty() ? 0.0 : t.back(); }
};

/// Stops at every waypoint; each straight segment takes the least time a synchronised
/// trapezoidal (or triangular) profile allows. Without `max_jerk` (empty) the trajectory
/// follows the path exactly (so the path's collision check is the trajectory's), sampled
/// every `dt` seconds and at every waypoint; with it, averaged as the file says (and then
/// re-checked by the caller). Limits are positive per joint; `path` has at least one state.
Trajectory TimeParameterize(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& max_velocity,
                            const Eigen::VectorXd& max_acceleration, double dt = 0.01,
                            const Eigen::VectorXd& max_jerk = Eigen::VectorXd());

/// Passes through the waypoints without stopping: each corner is rounded by a circular arc
/// (in joint space) that leaves the corner by at most `max_deviation` (rad, or m for a
/// prismatic joint), and the path then runs at the fastest speed its velocity and
/// acceleration limits allow, found on a grid of `step` along it (a forward and a
/// backward pass, as numerical time-optimal path parameterisation does). At rest at both
/// ends. It leaves the waypoints' straight segments near each corner: a caller re-checks
/// it for collision. Jerk is bounded when `max_jerk` is given.
Trajectory TimeParameterizeAlongPath(const std::vector<Eigen::VectorXd>& path,
                                     const Eigen::VectorXd& max_velocity,
                                     const Eigen::VectorXd& max_acceleration,
                                     double max_deviation = 0.05, double dt = 0.01,
                                     double step = 1e-3,
                                     const Eigen::VectorXd& max_jerk = Eigen::VectorXd());

/// The least time of one straight segment from rest to rest.
double SegmentDuration(const Eigen::VectorXd& delta, const Eigen::VectorXd& max_velocity,
                       const Eigen::VectorXd& max_acceleration);

}  // namespace mrtmp::motion
