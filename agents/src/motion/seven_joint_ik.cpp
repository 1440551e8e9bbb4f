#include "mrtmp/motion/seven_joint_ik.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "mrtmp/common/scene_generator.h"

namespace mrtmp::motion {

namespace {

// A solution is kept when its forward kinematics is this close to the pose (m, and the
// Frobenius norm of the rotations' difference): the closed form is exact up to rounding,
// which grows near singular poses.
constexpr double kFkTolerance = 1e-6;
// Below this, a quantity the solution divides by makes the pose singular for that branch.
constexpr double kSingular = 1e-9;
// A solution past a joint limit by at most this much (rad) is a near miss: the pose may be
// reached with that joint at its limit, at a value of the free joint between samples.
constexpr double kNearMiss = 0.2;
// Configurations the recognition of the layout recovers.
constexpr int kRecognitionTrials = 8;

Eigen::Matrix3d RotZ(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

Pose RotZPose(double a) {
  Pose X = Pose::Identity();
  X.linear() = RotZ(a);
  return X;
}

// How far `a` lies outside [lo, hi] (0 inside), `a` set to its representative (mod 2 pi)
// nearest the interval, clamped into it when within rounding.
double Excess(double& a, double lo, double hi) {
  constexpr double kRounding = 1e-12;
  if (!std::isfinite(a)) return std::numeric_limits<double>::infinity();
  // The representative nearest the interval's middle is the one nearest the interval.
  const double mid = 0.5 * (lo + hi);
  a = mid + std::remainder(a - mid, 2 * M_PI);
  const double excess = a < lo ? lo - a : a > hi ? a - hi : 0;
  if (excess <= kRounding) {
    a = std::clamp(a, lo, hi);
    return 0;
  }
  return excess;
}

// The angles x with p cos x + q sin x = r: none, or two (equal at the boundary).
int SolveTrig(double p, double q, double r, std::array<double, 2>& x) {
  const double norm = std::hypot(p, q);
  if (norm < kSingular) return 0;
  // Beyond 1 by rounding only: the arm stretched or folded to its limit.
  double c = r / norm;
  if (std::abs(c) > 1 + 1e-12) return 0;
  c = std::clamp(c, -1.0, 1.0);
  const double phi = std::atan2(q, p), delta = std::acos(c);
  x = {phi + delta, phi - delta};
  return delta < kSingular ? 1 : 2;
}

}  // namespace

Pose SevenJointIk::Tip(const double* angles) const {
  Pose X = X_BP1_;
  for (int k = 0; k < 7; ++k) X = X * X_J_[k] * RotZPose(angles[k]);
  return X * X_7T_;
}

std::optional<SevenJointIk> SevenJointIk::ForChain(std::shared_ptr<const RobotModel> model,
                                                   int tip_link) {
  if (!model || tip_link < 0 || tip_link >= static_cast<int>(model->links().size()))
    return std::nullopt;
  SevenJointIk ik;
  std::vector<int> joints;  // model joint indices of the chain's moving joints
  for (int link : model->Chain(tip_link)) {
    const int j = model->links()[link].joint;
    if (j < 0 || model->joints()[j].type == ModelJoint::Type::kFixed) continue;
    const ModelJoint& joint = model->joints()[j];
    if (joint.type != ModelJoint::Type::kRevolute || joint.q_index < 0 || joint.multiplier != 1 ||
        joint.offset != 0 || !joint.axis.isApprox(Eigen::Vector3d::UnitZ(), 1e-12)) {
      return std::nullopt;
    }
    joints.push_back(j);
    ik.q_.push_back(joint.q_index);
  }
  if (joints.size() != 7) return std::nullopt;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model->num_q());
  ik.X_BP1_ = model->LinkPose(zero, model->joints()[joints[0]].parent_link);
  for (int j : joints) ik.X_J_.push_back(model->joints()[j].X_PJ);
  ik.X_7T_ = model->LinkPose(zero, model->joints()[joints[6]].child_link).inverse() *
             model->LinkPose(zero, tip_link);
  // Joints 2 and 3 turn about one axis each through the shoulder point and, between them,
  // about the y (or -y) axis of joint 1's frame: the shoulder is a z-y-z wrist.
  const Eigen::Matrix3d PQ = ik.X_J_[1].linear() * ik.X_J_[2].linear();
  const Eigen::Vector3d a = ik.X_J_[1].linear().col(2);
  if (!PQ.isApprox(Eigen::Matrix3d::Identity(), 1e-9) || std::abs(std::abs(a.y()) - 1) > 1e-9) {
    return std::nullopt;
  }
  ik.p_BS_ = (ik.X_BP1_ * ik.X_J_[0] * ik.X_J_[1]).translation();
  ik.p_3S_ = ik.X_J_[2].inverse().translation();
  const Eigen::Vector3d t5 = ik.X_J_[4].translation();
  const auto elbow = [&](double q4) {
    return ((ik.X_J_[3] * RotZPose(q4)) * t5 - ik.p_3S_).squaredNorm();
  };
  const double f0 = elbow(0), fpi = elbow(M_PI), fhalf = elbow(M_PI / 2);
  ik.elbow_a_ = (f0 + fpi) / 2;
  ik.elbow_b_ = (f0 - fpi) / 2;
  ik.elbow_c_ = fhalf - ik.elbow_a_;
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d e5 = ik.X_J_[4].linear().col(2);
  if (std::abs(e5.z()) > 1e-9) return std::nullopt;
  Eigen::Matrix3d F4;
  F4 << z, e5, z.cross(e5);
  ik.F4_T_ = F4.transpose();
  ik.model_ = std::move(model);
  // The layout holds when the closed form recovers configurations of the model itself.
  SeededRandom rng(7);
  std::vector<Eigen::VectorXd> found;
  for (int t = 0; t < kRecognitionTrials; ++t) {
    Eigen::VectorXd q = zero;
    for (int qi : ik.q_) q[qi] = rng.Uniform(ik.model_->lower()[qi], ik.model_->upper()[qi]);
    const Pose X_BT = ik.model_->LinkPose(q, tip_link);
    found.clear();
    ik.Solve(X_BT, q[ik.q_[6]], q, found);
    bool recovered = false;
    for (const Eigen::VectorXd& s : found)
      recovered = recovered || (s - q).cwiseAbs().maxCoeff() < 1e-6;
    if (!recovered) return std::nullopt;
  }
  return ik;
}

int SevenJointIk::Solve(const Pose& X_BT, double q_last, const Eigen::VectorXd& base,
                        std::vector<Eigen::VectorXd>& out, std::vector<NearMiss>* near) const {
  const Eigen::VectorXd& lo = model_->lower();
  const Eigen::VectorXd& hi = model_->upper();
  const double slack = near ? kNearMiss : 0;
  const double excess7 = Excess(q_last, lo[q_[6]], hi[q_[6]]);
  if (excess7 > 0) return 0;
  // Joint 6's frame, from the tip back through joint 7; its origin is the wrist point W.
  const Pose X_B6 = X_BT * (X_J_[6] * RotZPose(q_last) * X_7T_).inverse();
  const Eigen::Matrix3d& R_B6 = X_B6.linear();
  const Eigen::Vector3d d_B = p_BS_ - X_B6.translation();  // from W to the shoulder
  const int before = static_cast<int>(out.size());
  // The elbow: |W - S| depends on joint 4 alone.
  std::array<double, 2> q4s{};
  const int n4 = SolveTrig(elbow_b_, elbow_c_, d_B.squaredNorm() - elbow_a_, q4s);
  const Eigen::Matrix3d& R_X6 = X_J_[5].linear();
  const Eigen::Vector3d c6 = R_X6.row(2).transpose();  // joint 5's axis in link 6, at q6 = 0
  const Eigen::Vector3d v = R_B6.transpose() * d_B;
  const Eigen::Vector3d e5 = X_J_[4].linear().col(2);
  const Eigen::Matrix3d R_P1 = (X_BP1_.linear() * X_J_[0].linear()).transpose();
  const double shoulder_sign = X_J_[1].linear()(1, 2) > 0 ? 1 : -1;
  for (int i4 = 0; i4 < n4; ++i4) {
    double q4 = q4s[i4];
    const double excess4 = Excess(q4, lo[q_[3]], hi[q_[3]]);
    if (excess4 > slack) continue;
    // In link 4, the vector from W to S, and joint 5's axis: their angle fixes joint 6, and
    // their cross product is along joint 4's axis.
    const Eigen::Vector3d u4 = (X_J_[3] * RotZPose(q4)).inverse() * p_3S_ - X_J_[4].translation();
    const double kz = e5.cross(u4).z();
    if (std::abs(kz) < kSingular) continue;
    std::array<double, 2> q6s{};
    const int n6 = SolveTrig(c6.x() * v.x() + c6.y() * v.y(), c6.y() * v.x() - c6.x() * v.y(),
                             e5.dot(u4) - c6.z() * v.z(), q6s);
    for (int i6 = 0; i6 < n6; ++i6) {
      double q6 = q6s[i6];
      const double excess6 = std::max(excess4, Excess(q6, lo[q_[5]], hi[q_[5]]));
      if (excess6 > slack) continue;
      const Eigen::Matrix3d R_B5 = R_B6 * RotZ(-q6) * R_X6.transpose();
      const Eigen::Vector3d z5 = R_B5.col(2);
      const Eigen::Vector3d z4 = z5.cross(d_B) / kz;
      Eigen::Matrix3d G;
      G << z4, z5, z4.cross(z5);
      const Eigen::Matrix3d R_B4 = G * F4_T_;
      const Eigen::Matrix3d M5 = X_J_[4].linear().transpose() * R_B4.transpose() * R_B5;
      double q5 = std::atan2(M5(1, 0), M5(0, 0));
      const double excess5 = std::max(excess6, Excess(q5, lo[q_[4]], hi[q_[4]]));
      if (excess5 > slack) continue;
      const Eigen::Matrix3d R_B3 = R_B4 * RotZ(-q4) * X_J_[3].linear().transpose();
      // The shoulder, N = Rz(q1) Ry(+-q2) Rz(q3): two branches, one at q2 = 0.
      const Eigen::Matrix3d N = R_P1 * R_B3;
      const double sb = std::hypot(N(0, 2), N(1, 2));
      std::array<std::array<double, 3>, 2> shoulders{};
      int ns = 0;
      if (sb < kSingular) {
        const double q1 = std::clamp(base[q_[0]], lo[q_[0]], hi[q_[0]]);
        shoulders[ns++] = {q1, 0, std::atan2(N(1, 0), N(0, 0)) - q1};
      } else {
        const double b = std::atan2(sb, N(2, 2));
        shoulders[ns++] = {std::atan2(N(1, 2), N(0, 2)), b, std::atan2(N(2, 1), -N(2, 0))};
        shoulders[ns++] = {std::atan2(-N(1, 2), -N(0, 2)), -b, std::atan2(-N(2, 1), N(2, 0))};
      }
      for (int is = 0; is < ns; ++is) {
        std::array<double, 7> q = {shoulders[is][0],
                                   shoulder_sign * shoulders[is][1],
                                   shoulders[is][2],
                                   q4,
                                   q5,
                                   q6,
                                   q_last};
        double excess = excess5;
        for (int k = 0; k < 3 && excess <= slack; ++k) {
          excess = std::max(excess, Excess(q[k], lo[q_[k]], hi[q_[k]]));
        }
        if (excess > slack) continue;
        const Pose X = Tip(q.data());
        // Written so that a non-finite pose fails too.
        if (!((X.translation() - X_BT.translation()).norm() <= kFkTolerance &&
              (X.linear() - X_BT.linear()).norm() <= kFkTolerance)) {
          continue;
        }
        Eigen::VectorXd s = base;
        for (int k = 0; k < 7; ++k) s[q_[k]] = std::clamp(q[k], lo[q_[k]], hi[q_[k]]);
        if (excess > 0) {
          near->push_back({std::move(s), excess});
        } else {
          out.push_back(std::move(s));
        }
      }
    }
  }
  return static_cast<int>(out.size()) - before;
}

}  // namespace mrtmp::motion
