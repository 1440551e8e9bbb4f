#include "mrtmp/motion/collision_checker.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <fmt/format.h>

namespace mrtmp::motion {

bool CollisionChecker::IsMotionValid(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                                     double max_step) const {
  if (!IsStateValid(q1)) return false;
  const int n = StepsFor(q0, q1, max_step);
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

bool CollisionChecker::IsMotionValidWithin(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                                           double resolution) const {
  return IsMotionValid(q0, q1, JointStepFor(MotionRadii(), q0, q1, resolution));
}

std::optional<Eigen::VectorXd> CollisionChecker::FirstInvalidState(const Eigen::VectorXd& q0,
                                                                   const Eigen::VectorXd& q1,
                                                                   double resolution) const {
  const int n = StepsFor(q0, q1, JointStepFor(MotionRadii(), q0, q1, resolution));
  for (int k = 0; k <= n; ++k) {
    const Eigen::VectorXd q = q0 + (q1 - q0) * (static_cast<double>(k) / n);
    if (!IsStateValid(q)) return q;
  }
  return std::nullopt;
}

std::string CollisionChecker::Explain(const Eigen::VectorXd& q) const {
  if (q.size() != num_q()) return fmt::format("{} joint values for {} joints", q.size(), num_q());
  if (IsStateValid(q)) return "valid";
  std::string s;
  const auto pairs = Collisions(q);
  for (std::size_t i = 0; i < pairs.size() && i < 5; ++i) s += fmt::format("{}{}-{}", i ? ", " : "", pairs[i].a, pairs[i].b);
  return s.empty() ? std::string("out of limits (or touching)") : s;
}

void GrowMotionRadii(const RobotModel& model, int link, double extent, Eigen::VectorXd& radii) {
  double offset = 0;
  const auto chain = model.Chain(link);
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const ModelLink& l = model.links()[*it];
    if (l.joint < 0) break;
    const ModelJoint& j = model.joints()[l.joint];
    if (j.type == ModelJoint::Type::kRevolute) {
      radii[j.q_index] = std::max(radii[j.q_index], std::abs(j.multiplier) * (offset + extent));
    }
    offset += j.X_PJ.translation().norm();
  }
}

int StepsFor(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double max_step) {
  return std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / max_step)));
}

double JointStepFor(const Eigen::VectorXd& radii, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                    double resolution) {
  const Eigen::VectorXd d = (b - a).cwiseAbs();
  const double travel = radii.dot(d);
  return travel > 1e-12 ? resolution * d.maxCoeff() / travel : resolution;
}

}  // namespace mrtmp::motion
