#include "mrtmp/motion/trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mrtmp::motion {

namespace {

// The path parameter s in [0, 1] of a segment moves with speed <= V and acceleration <=
// A: the limits of the joint that binds most.
struct Profile {
  double V = 0, A = 0, T = 0, t_ramp = 0;
  double s(double t) const {
    if (t <= 0) return 0;
    if (t >= T) return 1;
    const double v_peak = A * t_ramp;
    if (t < t_ramp) return 0.5 * A * t * t;
    const double s_ramp = 0.5 * A * t_ramp * t_ramp;
    if (t < T - t_ramp) return s_ramp + v_peak * (t - t_ramp);
    const double r = T - t;
    return 1 - 0.5 * A * r * r;
  }
  double sd(double t) const {
    if (t <= 0 || t >= T) return 0;
    if (t < t_ramp) return A * t;
    if (t < T - t_ramp) return A * t_ramp;
    return A * (T - t);
  }
};

Profile MakeProfile(const Eigen::VectorXd& delta, const Eigen::VectorXd& vmax, const Eigen::VectorXd& amax) {
  Profile p;
  p.V = std::numeric_limits<double>::infinity();
  p.A = std::numeric_limits<double>::infinity();
  for (int j = 0; j < delta.size(); ++j) {
    const double d = std::abs(delta[j]);
    if (d < 1e-12) continue;
    p.V = std::min(p.V, vmax[j] / d);
    p.A = std::min(p.A, amax[j] / d);
  }
  if (!std::isfinite(p.V)) return p;  // no motion
  if (p.V * p.V / p.A < 1) {
    p.t_ramp = p.V / p.A;            // trapezoid: accelerate, cruise at V, decelerate
    p.T = 1 / p.V + p.t_ramp;
  } else {
    p.t_ramp = std::sqrt(1 / p.A);   // triangle: never reaches V
    p.T = 2 * p.t_ramp;
  }
  return p;
}

}  // namespace

double SegmentDuration(const Eigen::VectorXd& delta, const Eigen::VectorXd& max_velocity,
                       const Eigen::VectorXd& max_acceleration) {
  return MakeProfile(delta, max_velocity, max_acceleration).T;
}

Trajectory TimeParameterize(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& max_velocity,
                            const Eigen::VectorXd& max_acceleration, double dt) {
  Trajectory traj;
  if (path.empty()) return traj;
  traj.t.push_back(0);
  traj.q.push_back(path[0]);
  traj.qd.push_back(Eigen::VectorXd::Zero(path[0].size()));
  double t0 = 0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::VectorXd delta = path[i + 1] - path[i];
    const Profile p = MakeProfile(delta, max_velocity, max_acceleration);
    if (p.T <= 0) continue;
    const int steps = std::max(1, static_cast<int>(std::ceil(p.T / dt)));
    for (int k = 1; k <= steps; ++k) {
      const double t = p.T * k / steps;
      traj.t.push_back(t0 + t);
      traj.q.push_back(path[i] + p.s(t) * delta);
      traj.qd.push_back(p.sd(t) * delta);
    }
    t0 += p.T;
  }
  return traj;
}

}  // namespace mrtmp::motion
