#pragma once

// Test helpers: trajectories for a Panda in the world's tests, from tool poses, with a
// small damped-least-squares IK on common's RobotModel (the agents' IK is theirs).

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/robot_model.h"
#include "mrtmp/world/simulation.h"

namespace mrtmp::world::testing {

inline const RobotModel& Panda() {
  static const RobotModel model(
      LoadRobotDescription((DataDir() / "robots" / "panda.urdf").string()));
  return model;
}

/// The tool (panda_hand_tcp) pointing straight down, fingers closing along world y rotated
/// by `yaw`.
inline Pose TopDown(const Eigen::Vector3d& p_W, double yaw = 0) {
  return MakePose(p_W, M_PI, 0, 0) * MakePose({0, 0, 0}, 0, 0, -yaw);
}

/// Arm joints (7) that put the tool at X_WT, from `seed`; nothing when it does not converge.
inline std::optional<Eigen::VectorXd> SolveIk(const Pose& X_WB, const Pose& X_WT,
                                              const Eigen::VectorXd& seed) {
  const RobotModel& m = Panda();
  const int tcp = m.LinkIndex("panda_hand_tcp");
  const Pose X_BT = X_WB.inverse() * X_WT;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(m.num_q());
  q.head(7) = seed.head(7);
  q[7] = 0.04;
  for (int it = 0; it < 300; ++it) {
    Pose X_BL;
    const auto J = m.Jacobian(q, tcp, Eigen::Vector3d::Zero(), &X_BL);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = Eigen::AngleAxisd(X_BT.linear() * X_BL.linear().transpose()).angle() *
                  Eigen::AngleAxisd(X_BT.linear() * X_BL.linear().transpose()).axis();
    e.tail<3>() = X_BT.translation() - X_BL.translation();
    if (e.head<3>().norm() < 1e-5 && e.tail<3>().norm() < 1e-5) return Eigen::VectorXd(q.head(7));
    const Eigen::MatrixXd Ja = J.leftCols(7);
    const Eigen::MatrixXd A = Ja * Ja.transpose() + 1e-4 * Eigen::MatrixXd::Identity(6, 6);
    q.head(7) += Ja.transpose() * A.ldlt().solve(e);
    for (int j = 0; j < 7; ++j) q[j] = std::clamp(q[j], m.lower()[j] + 1e-3, m.upper()[j] - 1e-3);
  }
  return std::nullopt;
}

/// Builds a command through tool poses: straight lines between them, sampled every cm and
/// solved by IK, timed at a third of the velocity limits; gripper steps on arrival at a
/// pose, each followed by `settle` seconds of rest.
class CommandBuilder {
 public:
  CommandBuilder(std::string robot, const Pose& X_WB, const Eigen::VectorXd& q0,
                 std::uint64_t request, std::uint64_t epoch = 1)
      : X_WB_(X_WB), q_(q0.head(7)) {
    c_.robot_id = std::move(robot);
    c_.epoch = epoch;
    c_.request_id = request;
    for (int j = 0; j < 7; ++j) c_.joint_names.push_back(Panda().description().joints[j].name);
    Add(q_, 0);
    X_WT_ = Tool(q_);
  }

  Pose Tool(const Eigen::VectorXd& q7) const {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(8);
    q.head(7) = q7;
    return X_WB_ * Panda().LinkPose(q, Panda().LinkIndex("panda_hand_tcp"));
  }

  /// Joint-space move to the IK solution of X_WT (not straight in space).
  CommandBuilder& JointMoveTo(const Pose& X_WT) {
    const auto q = SolveIk(X_WB_, X_WT, q_);
    EXPECT_TRUE(q.has_value()) << "IK failed for " << X_WT.translation().transpose();
    if (!q) return *this;
    const int n = 20;
    const Eigen::VectorXd start = q_;
    for (int i = 1; i <= n; ++i) Step(start + (*q - start) * i / double(n));
    X_WT_ = X_WT;
    return *this;
  }

  /// Straight line of the tool to X_WT.
  CommandBuilder& LineTo(const Pose& X_WT) {
    const Eigen::Vector3d a = X_WT_.translation();
    const Eigen::Vector3d b = X_WT.translation();
    const Eigen::Quaterniond qa(X_WT_.linear()), qb(X_WT.linear());
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.01)));
    for (int i = 1; i <= n; ++i) {
      const double s = i / double(n);
      const auto q = SolveIk(X_WB_, MakePose(a + (b - a) * s, qa.slerp(s, qb)), q_);
      EXPECT_TRUE(q.has_value()) << "IK failed on the line to " << b.transpose();
      if (!q) return *this;
      Step(*q);
    }
    X_WT_ = X_WT;
    return *this;
  }

  CommandBuilder& Gripper(bool close, double width, const std::string& object = "",
                          double settle = 0.2) {
    c_.gripper.push_back({t_, close, width, object});
    Add(q_, t_ + settle);
    return *this;
  }

  CommandBuilder& Wait(double seconds) {
    Add(q_, t_ + seconds);
    return *this;
  }

  /// The world version the command is made against.
  CommandBuilder& Version(std::uint64_t world_version) {
    c_.world_version = world_version;
    return *this;
  }

  const Eigen::VectorXd& q() const { return q_; }
  ArmCommand Build() const { return c_; }

 private:
  void Step(const Eigen::VectorXd& q) {
    const RobotModel& m = Panda();
    double dt = 0.02;
    for (int j = 0; j < 7; ++j) dt = std::max(dt, std::abs(q[j] - q_[j]) / (m.velocity()[j] / 3));
    Add(q, t_ + dt);
  }
  void Add(const Eigen::VectorXd& q, double t) {
    q_ = q;
    t_ = t;
    c_.waypoints.push_back({t, q, {}, {}});
  }

  Pose X_WB_;
  Eigen::VectorXd q_;
  Pose X_WT_ = Pose::Identity();
  double t_ = 0;
  ArmCommand c_;
};

}  // namespace mrtmp::world::testing
