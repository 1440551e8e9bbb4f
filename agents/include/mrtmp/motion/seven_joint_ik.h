#pragma once

/// @file
/// Closed-form inverse kinematics of a 7-joint arm of the Franka Emika arm's layout:
/// a spherical shoulder (joints 1 to 3), an elbow offset sideways at joint 4, joints 5 and
/// 6 meeting at the wrist point, and joint 7 offset from joint 6. With the last joint's
/// angle given (the arm's free parameter, as in He and Liu's geometric solver, 2021), the
/// pose has at most 8 solutions: 2 elbows x 2 wrists x 2 shoulders. The solution is
/// derived from the model's own joint frames, so any URDF of this layout with revolute
/// joints of ranges under 2 pi works; a chain of another layout (or with continuous
/// joints) is not recognised (ForChain) and is left to the numerical solver.

#include <memory>
#include <optional>
#include <vector>

#include "mrtmp/common/robot_model.h"

namespace mrtmp::motion {

/// Thread safety: immutable after ForChain; Solve may be called from several threads.
class SevenJointIk {
 public:
  /// The solver for the chain from the model's root to `tip_link`, or nullopt when that
  /// chain is not of that layout: seven revolute joints about their frames' z axes,
  /// only fixed joints after the last, and the closed form recovering random configurations
  /// of the model exactly (checked here, against the model's forward kinematics).
  static std::optional<SevenJointIk> ForChain(std::shared_ptr<const RobotModel> model,
                                              int tip_link);

  /// A solution that would take some joint past its limit, by `excess` rad at most (the
  /// worst joint), clamped into the limits. Its pose is off, but it is a good seed for a
  /// numerical solver: the pose may well be reached with that joint at its limit and the
  /// free joint a little elsewhere.
  struct NearMiss {
    Eigen::VectorXd q;
    double excess = 0;
  };

  /// Appends to `out` the joint vectors that put the tip at X_BT (root frame B) with the
  /// last chain joint at `q_last`, within the joint limits: up to 8, each a copy of `base`
  /// with the chain's entries replaced, each checked by forward kinematics to 1e-6 m (and
  /// 1e-6 in the Frobenius norm of the rotations' difference). Returns how many it
  /// appended. Solutions past a limit by at most 0.2 rad go to `near` when given. Singular
  /// poses yield fewer solutions than exist: the shoulder at q2 = 0 (one of the two there),
  /// the line from the wrist point to the shoulder along joint 5's axis (none; on the
  /// Franka arm only at q4 = 0 or 2.63, outside its limits). Non-finite input yields none.
  int Solve(const Pose& X_BT, double q_last, const Eigen::VectorXd& base,
            std::vector<Eigen::VectorXd>& out, std::vector<NearMiss>* near = nullptr) const;

  /// Entries of q the chain moves, root first (7).
  const std::vector<int>& chain_joints() const { return q_; }

 private:
  SevenJointIk() = default;
  /// The tip's pose for the chain's 7 angles (the model's kinematics, without its tree walk).
  Pose Tip(const double* angles) const;

  std::shared_ptr<const RobotModel> model_;
  std::vector<int> q_;     ///< q entries of the 7 joints
  Pose X_BP1_;             ///< joint 1's frame in B, its motion excluded
  std::vector<Pose> X_J_;  ///< X_PJ of joints 1..7
  Pose X_7T_;              ///< the tip in the frame of joint 7's child link
  Eigen::Vector3d p_BS_;   ///< the shoulder point (joints 1 to 3 meet there)
  Eigen::Vector3d p_3S_;   ///< the shoulder point in link 3's frame
  double elbow_a_ = 0, elbow_b_ = 0, elbow_c_ = 0;  ///< |W - S|^2 = a + b cos q4 + c sin q4
  Eigen::Matrix3d F4_T_;  ///< transposed basis of link 4: its z, joint 5's axis, their cross
};

}  // namespace mrtmp::motion
