#include "mrtmp/motion/grasp.h"

#include <cmath>

#include <fmt/format.h>

namespace mrtmp::motion {

namespace {

// The TCP orientation whose z is `approach` (horizontal), y horizontal and x down (up
// when flipped).
Eigen::Matrix3d HandFrame(const Eigen::Vector3d& approach, bool flipped) {
  const Eigen::Vector3d z = approach.normalized();
  Eigen::Vector3d y = Eigen::Vector3d::UnitZ().cross(z).normalized();
  if (flipped) y = -y;
  Eigen::Matrix3d R;
  R.col(0) = y.cross(z);
  R.col(1) = y;
  R.col(2) = z;
  return R;
}

Eigen::Vector3d Horizontal(const Eigen::Vector3d& v) { return {v.x(), v.y(), 0}; }

}  // namespace

std::vector<double> GraspAngles(int n) {
  std::vector<double> out;
  for (int i = 0; i < n; ++i) out.push_back(-M_PI / 2 + M_PI * i / std::max(1, n - 1));
  return out;
}

Expected<SideGrasp, std::string> MakeSideGrasp(const SceneObject& object, const Pose& X_WB,
                                               double angle, bool flipped,
                                               const GraspOptions& options) {
  using Result = Expected<SideGrasp, std::string>;
  if (TiltOf(object.X_WO.rotation()) > options.max_tilt) {
    return Result::Failure(
        fmt::format("object {} is not upright: only upright objects are side-grasped", object.id));
  }
  const Eigen::Vector3d centre = object.X_WO.translation();
  Eigen::Vector3d toward = Horizontal(centre - X_WB.translation());
  if (toward.norm() < 1e-6) toward = X_WB.rotation().col(0);
  toward = Horizontal(toward).normalized();
  const Eigen::Vector3d approach = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()) * toward;

  SideGrasp g;
  g.angle = angle;
  g.flipped = flipped;
  const Eigen::Matrix3d R = HandFrame(approach, flipped);
  // Width across the fingers (the TCP's y axis).
  const Eigen::Vector3d y = R.col(1);
  if (object.shape.kind == Shape::Kind::kCylinder) {
    g.width = 2 * object.shape.radius;
  } else {
    const Eigen::Matrix3d& Ro = object.X_WO.rotation();
    g.width = 0;
    for (int k = 0; k < 3; ++k) g.width += std::abs(y.dot(Ro.col(k))) * object.shape.box_size[k];
  }
  g.opening = g.width + options.clearance;
  if (g.opening > options.max_opening) {
    return Result::Failure(
        fmt::format("object {} is {:.3f} m wide across the fingers at {:.2f} rad; the hand opens "
                    "{:.3f} m",
                    object.id, g.width, angle, options.max_opening));
  }
  // Half the object's depth along the approach; the TCP stops short of the centre when
  // the palm would otherwise touch it.
  double half_depth = 0;
  if (object.shape.kind == Shape::Kind::kCylinder) {
    half_depth = object.shape.radius;
  } else {
    const Eigen::Matrix3d& Ro = object.X_WO.rotation();
    for (int k = 0; k < 3; ++k)
      half_depth += std::abs(approach.dot(Ro.col(k))) * object.shape.box_size[k] / 2;
  }
  const double back =
      std::isfinite(options.palm_distance)
          ? std::max(0.0, half_depth + options.palm_clearance - options.palm_distance)
          : 0.0;
  g.X_WG = MakePose(centre - back * approach, Eigen::Quaterniond(R));
  g.X_WPre = g.X_WG;
  g.X_WPre.translation() -= options.pregrasp_distance * approach;
  g.X_WLift = g.X_WG;
  g.X_WLift.translation().z() += options.lift_height;
  g.X_TO = g.X_WG.inverse() * object.X_WO;
  return g;
}

double PalmDistance(const RobotModel& model, const std::string& hand_link,
                    const std::string& tool_link) {
  const int hand = model.LinkIndex(hand_link), tool = model.LinkIndex(tool_link);
  if (hand < 0 || tool < 0) return std::numeric_limits<double>::infinity();
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_q());
  const Pose X_TH = model.LinkPose(q, tool).inverse() * model.LinkPose(q, hand);
  double nearest = -std::numeric_limits<double>::infinity();  // largest z of the palm in T
  for (const auto& g : model.links()[hand].collisions) {
    const Pose X_TG = X_TH * g.X_LG;
    const Eigen::Vector3d z_G = X_TG.linear().transpose().col(2);  // T's z in G
    double extent = 0;
    switch (g.kind) {
      case LinkGeometry::Kind::kSphere:
        extent = g.radius;
        break;
      case LinkGeometry::Kind::kCylinder: {
        const double c = std::min(1.0, std::abs(z_G.z()));
        extent = c * g.length / 2 + g.radius * std::sqrt(1 - c * c);
        break;
      }
      case LinkGeometry::Kind::kBox:
        extent = z_G.cwiseAbs().dot(g.box_size) / 2;
        break;
    }
    nearest = std::max(nearest, X_TG.translation().z() + extent);
  }
  return std::isfinite(nearest) ? -nearest : std::numeric_limits<double>::infinity();
}

Placement MakePlacement(const SceneObject& object, const Pose& X_TO, const Eigen::Vector3d& slot,
                        const Pose& X_WB, const GraspOptions& options, double yaw_offset) {
  // The object upright on the slot; its yaw such that the hand's approach points away
  // from the robot's base.
  const Eigen::Vector3d away = Horizontal(slot - X_WB.translation()).normalized();
  const Pose X_OT = X_TO.inverse();
  // Approach (TCP z) expressed in the object frame, projected on its horizontal plane.
  const Eigen::Vector3d a_O = X_OT.rotation().col(2);
  const double yaw = std::atan2(away.y(), away.x()) + yaw_offset - std::atan2(a_O.y(), a_O.x());
  const double half_height =
      (HighestPoint(object.shape, Pose::Identity()) - LowestPoint(object.shape, Pose::Identity())) /
      2;
  const Pose X_WO = MakePose({slot.x(), slot.y(), slot.z() + half_height + 0.005}, 0, 0, yaw);
  Placement p;
  p.X_WG = X_WO * X_OT;
  p.X_WPre = p.X_WG;
  p.X_WPre.translation().z() += options.lift_height;
  return p;
}

}  // namespace mrtmp::motion
