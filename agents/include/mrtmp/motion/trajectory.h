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

/// The least time of one straight segment from rest to rest.
double SegmentDuration(const Eigen::VectorXd& delta, const Eigen::VectorXd& max_velocity,
                       const Eigen::VectorXd& max_acceleration);

}  // namespace mrtmp::motion
