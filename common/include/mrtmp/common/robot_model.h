#pragma once

/// @file
/// A robot's kinematic tree and collision geometry, built from its URDF description:
/// forward kinematics of every link and the geometric Jacobian. Shared by the world
/// (which builds the arm's bodies from it) and the agents (which plan with it).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mrtmp/common/geometry.h"
#include "mrtmp/common/robot_description.h"

namespace mrtmp {

/// One collision element of a link, in the link frame.
struct LinkGeometry {
  enum class Kind { kBox, kCylinder, kSphere };
  Kind kind = Kind::kSphere;
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  ///< full sides (box)
  double radius = 0;                                   ///< cylinder, sphere
  double length = 0;                                   ///< cylinder, along z
  Pose X_LG = Pose::Identity();
};

/// Radius of the smallest sphere about the element's own frame origin that holds it.
double BoundingRadius(const LinkGeometry& g);

struct ModelLink {
  std::string name;
  int parent = -1;  ///< parent link index, -1 for the root
  int joint = -1;   ///< index of the joint from the parent, -1 for the root
  std::vector<LinkGeometry> collisions;
};

struct ModelJoint {
  enum class Type { kFixed, kRevolute, kPrismatic };
  std::string name;
  Type type = Type::kFixed;
  int parent_link = -1;
  int child_link = -1;
  Pose X_PJ = Pose::Identity();                     ///< joint frame in the parent link frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< in the joint frame, unit length
  /// Which entry of q drives the joint: its own (q_index), or, for a mimic joint, another
  /// one's, as value = multiplier * q[q_index] + offset. -1 for a fixed joint.
  int q_index = -1;
  double multiplier = 1;
  double offset = 0;
};

/// Immutable after construction; const methods are safe to call from several threads.
class RobotModel {
 public:
  /// Builds the tree; links come parents first. Throws ConfigError for meshes or
  /// geometry it cannot represent.
  explicit RobotModel(const RobotDescription& description);

  const RobotDescription& description() const { return description_; }
  const std::vector<ModelLink>& links() const { return links_; }
  const std::vector<ModelJoint>& joints() const { return joints_; }
  /// Number of entries of a joint vector (actuated, non-mimic joints).
  int num_q() const { return static_cast<int>(description_.joints.size()); }
  /// Index of a link, or -1.
  int LinkIndex(const std::string& name) const;

  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  const Eigen::VectorXd& velocity() const { return velocity_; }
  /// True when every entry of q is finite and within its limits (plus `tolerance`).
  bool WithinLimits(const Eigen::VectorXd& q, double tolerance = 0) const;

  /// The pose X_BL of every link in the root (base) frame B at q.
  void ForwardKinematics(const Eigen::VectorXd& q, std::vector<Pose>& X_BL) const;
  /// The pose of one link.
  Pose LinkPose(const Eigen::VectorXd& q, int link) const;

  /// The 6 x num_q() geometric Jacobian of point p_L of `link`, in B: rows 0-2 map qdot to
  /// the link's angular velocity, rows 3-5 to the point's linear velocity. The link's pose,
  /// which it computes on the way, goes to `X_BL` when given.
  Eigen::Matrix<double, 6, Eigen::Dynamic> Jacobian(
      const Eigen::VectorXd& q, int link, const Eigen::Vector3d& p_L = Eigen::Vector3d::Zero(),
      Pose* X_BL = nullptr) const;

  /// For each entry of q, a bound of how far (m) any point of the robot's collision
  /// geometry moves per unit change of that entry (rad or m). The points of the robot move
  /// at most MotionRadii().dot(|dq|) between two joint vectors dq apart on a straight
  /// segment: the basis of step sizes that bound the motion in space, not in joints.
  const Eigen::VectorXd& MotionRadii() const { return motion_radii_; }

  /// Links of the chain from the root to `link`, root first.
  std::vector<int> Chain(int link) const;

  /// A sphere in the root frame B that holds every point of the collision geometry at
  /// every joint vector within the limits: how far the robot can reach, for anything that
  /// must know which robots can never touch each other (the world's work cells). Centred
  /// on the origin of the first moving joint when the root carries one (no joint moves
  /// that point), else on the root's origin; the radius adds the link offsets along each
  /// chain, as MotionRadii does. A bound, not the workspace (1.16 m for the default robot).
  struct ReachSphere {
    Eigen::Vector3d p_B = Eigen::Vector3d::Zero();
    double radius = 0;
  };
  const ReachSphere& Reach() const { return reach_; }

 private:
  Pose JointMotion(const ModelJoint& j, const Eigen::VectorXd& q) const;

  RobotDescription description_;
  std::vector<ModelLink> links_;
  std::vector<ModelJoint> joints_;
  Eigen::VectorXd lower_, upper_, velocity_;
  Eigen::VectorXd motion_radii_;
  ReachSphere reach_;
};

}  // namespace mrtmp
