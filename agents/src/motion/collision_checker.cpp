#include "mrtmp/motion/collision_checker.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace mrtmp::motion {

bool CollisionChecker::IsMotionValid(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                                     double max_step) const {
  if (!IsStateValid(q1)) return false;
  const double span = (q1 - q0).cwiseAbs().maxCoeff();
  const int n = std::max(1, static_cast<int>(std::ceil(span / max_step)));
  // Interior states 1..n-1 in bisection order (middle first), then the start.
  std::vector<std::pair<int, int>> intervals{{0, n}};
  for (std::size_t k = 0; k < intervals.size(); ++k) {
    const auto [lo, hi] = intervals[k];
    if (hi - lo < 2) continue;
    const int mid = (lo + hi) / 2;
    if (!IsStateValid(q0 + (q1 - q0) * (static_cast<double>(mid) / n))) return false;
    intervals.emplace_back(lo, mid);
    intervals.emplace_back(mid, hi);
  }
  return IsStateValid(q0);
}

double JointStepFor(const RobotModel& model, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double resolution) {
  const Eigen::VectorXd d = (b - a).cwiseAbs();
  const double travel = model.MotionRadii().dot(d);
  return travel > 1e-12 ? resolution * d.maxCoeff() / travel : resolution;
}

}  // namespace mrtmp::motion
