#pragma once

/// @file
/// Time parameterisation of a joint-space path within velocity and acceleration limits.
/// The trajectory follows the path exactly (so the path's collision check is the
/// trajectory's) and stops at every waypoint; each straight segment takes the least time
/// a synchronised trapezoidal (or triangular) profile allows.

#include <vector>

#include <Eigen/Core>

namespace mrtmp::motion {

struct Trajectory {
  std::vector<double> t;                  ///< s from the start, increasing
  std::vector<Eigen::VectorXd> q;         ///< positions
  std::vector<Eigen::VectorXd> qd;        ///< velocities
  double duration() const { return t.empty() ? 0.0 : t.back(); }
};

/// Samples the timed path every `dt` seconds (and at every waypoint). Limits are
/// positive per joint; `path` has at least one state.
Trajectory TimeParameterize(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& max_velocity,
                            const Eigen::VectorXd& max_acceleration, double dt = 0.01);

/// Passes through the waypoints without stopping: each corner is rounded by a circular arc
/// (in joint space) that leaves the corner by at most `max_deviation` (rad, or m for a
/// prismatic joint), and the path then runs at the fastest speed its velocity and
/// acceleration limits allow, found on a grid of `step` along it (a forward and a
/// backward pass, as numerical time-optimal path parameterisation does). At rest at both
/// ends. It leaves the waypoints' straight segments near each corner: a caller re-checks
/// it for collision (or uses TimeParameterize, which does not). Jerk is not bounded.
Trajectory TimeParameterizeAlongPath(const std::vector<Eigen::VectorXd>& path,
                                     const Eigen::VectorXd& max_velocity,
                                     const Eigen::VectorXd& max_acceleration,
                                     double max_deviation = 0.05, double dt = 0.01,
                                     double step = 1e-3);

/// The least time of one straight segment from rest to rest.
double SegmentDuration(const Eigen::VectorXd& delta, const Eigen::VectorXd& max_velocity,
                       const Eigen::VectorXd& max_acceleration);

}  // namespace mrtmp::motion
