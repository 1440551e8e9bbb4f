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

// The horizontal unit vector from the robot's base towards the object.
Eigen::Vector3d Toward(const SceneObject& object, const Pose& X_WB) {
  Eigen::Vector3d toward = Horizontal(object.X_WO.translation() - X_WB.translation());
  if (toward.norm() < 1e-6) toward = Horizontal(X_WB.rotation().col(0));
  return toward.normalized();
}

// Angle 0 of a grasp from above: the closing axis across the line from the base.
Eigen::Vector3d ZeroClosingAxis(const SceneObject& object, const Pose& X_WB) {
  return Eigen::Vector3d::UnitZ().cross(Toward(object, X_WB));
}

double Wrapped(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// How an object rests, for a grasp from above: its vertical extent and family, or why it
// cannot be taken from above (it leans). `axis` gets a lying cylinder's axis.
struct Resting {
  GraspFamily family = GraspFamily::kTop;
  double extent = 0;  // m from its bottom to its top
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
};
Expected<Resting, std::string> RestingOf(const SceneObject& object, double max_tilt) {
  using Result = Expected<Resting, std::string>;
  const Eigen::Matrix3d& R = object.X_WO.rotation();
  Resting r;
  if (object.shape.kind == Shape::Kind::kCylinder) {
    r.axis = R.col(2);
    if (AxisTiltOf(R) <= max_tilt) {
      r.extent = object.shape.length;
    } else if (std::abs(r.axis.z()) <= std::sin(max_tilt)) {
      r.family = GraspFamily::kLying;
      r.extent = 2 * object.shape.radius;
    } else {
      return Result::Failure(fmt::format("object {} leans {:.2f} rad: neither upright nor lying",
                                         object.id, AxisTiltOf(R)));
    }
    return r;
  }
  int up = 0;
  R.row(2).cwiseAbs().maxCoeff(&up);
  const double lean = std::acos(std::min(1.0, std::abs(R(2, up))));
  if (lean > max_tilt) {
    return Result::Failure(
        fmt::format("object {} leans {:.2f} rad: no face of it is up", object.id, lean));
  }
  r.family = up == 2 ? GraspFamily::kTop : GraspFamily::kLying;
  r.extent = object.shape.box_size[up];
  r.axis = R.col(up);
  return r;
}

}  // namespace

const char* GraspFamilyName(GraspFamily family) {
  switch (family) {
    case GraspFamily::kSide:
      return "side";
    case GraspFamily::kTop:
      return "top";
    case GraspFamily::kLying:
      return "lying";
  }
  return "?";
}

GraspFamily ParseGraspFamily(const std::string& name) {
  for (GraspFamily f : {GraspFamily::kSide, GraspFamily::kTop, GraspFamily::kLying})
    if (name == GraspFamilyName(f)) return f;
  throw std::invalid_argument("not a grasp family: " + name);
}

const char* GraspSetName(GraspSet set) { return set == GraspSet::kSide ? "side" : "all"; }

Expected<SideGrasp, std::string> MakeTopGrasp(const SceneObject& object, const Pose& X_WB,
                                              double angle, const GraspOptions& options) {
  using Result = Expected<SideGrasp, std::string>;
  const auto resting = RestingOf(object, options.max_tilt);
  if (!resting) return Result::Failure(resting.error());
  const Eigen::Vector3d z = -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d y =
      Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()) * ZeroClosingAxis(object, X_WB);
  SideGrasp g;
  g.family = resting->family;
  g.angle = angle;
  const Eigen::Matrix3d& Ro = object.X_WO.rotation();
  if (object.shape.kind == Shape::Kind::kCylinder) {
    // A lying cylinder is closed on across its diameter only.
    if (g.family == GraspFamily::kLying && std::abs(y.dot(resting->axis)) > std::sin(0.2)) {
      return Result::Failure(fmt::format(
          "object {} lies: the fingers close across its diameter, not at {:.2f} rad", object.id,
          angle));
    }
    g.width = 2 * object.shape.radius;
  } else {
    for (int k = 0; k < 3; ++k) g.width += std::abs(y.dot(Ro.col(k))) * object.shape.box_size[k];
  }
  g.opening = g.width + options.clearance;
  if (g.opening > options.max_opening) {
    return Result::Failure(fmt::format(
        "object {} is {:.3f} m wide across the fingers from above at {:.2f} rad; the hand opens "
        "{:.3f} m",
        object.id, g.width, angle, options.max_opening));
  }
  const double half = resting->extent / 2;
  double depth = half;  // below the top, where the TCP closes
  if (std::isfinite(options.palm_distance))
    depth = std::min(half, options.palm_distance - options.palm_clearance);
  if (depth < 0.01) {
    return Result::Failure(
        fmt::format("object {}: the fingers reach {:.3f} m below the palm, too little to hold it",
                    object.id, depth));
  }
  Eigen::Matrix3d R;
  R.col(0) = y.cross(z);
  R.col(1) = y;
  R.col(2) = z;
  const Eigen::Vector3d centre = object.X_WO.translation();
  g.X_WG = MakePose({centre.x(), centre.y(), centre.z() + half - depth}, Eigen::Quaterniond(R));
  g.X_WPre = g.X_WG;
  g.X_WPre.translation().z() += options.pregrasp_distance;
  g.X_WLift = g.X_WG;
  g.X_WLift.translation().z() += options.lift_height;
  g.X_TO = g.X_WG.inverse() * object.X_WO;
  return g;
}

std::vector<double> TopGraspAngles(const SceneObject& object, const Pose& X_WB, int n,
                                   const GraspOptions& options) {
  const auto resting = RestingOf(object, options.max_tilt);
  if (!resting) return {};
  std::vector<double> out;
  const Eigen::Vector3d y0 = ZeroClosingAxis(object, X_WB);
  const auto angle_of = [&](const Eigen::Vector3d& y) {
    const Eigen::Vector3d h = Horizontal(y).normalized();
    return Wrapped(std::atan2(y0.cross(h).z(), y0.dot(h)));
  };
  const auto both_ways = [&](double a) {
    out.push_back(Wrapped(a));
    out.push_back(Wrapped(a + M_PI));
  };
  if (object.shape.kind == Shape::Kind::kCylinder) {
    if (resting->family == GraspFamily::kTop) {
      for (int k = 0; k < n; ++k) out.push_back(Wrapped(-M_PI + 2 * M_PI * k / std::max(1, n)));
    } else {
      both_ways(angle_of(Eigen::Vector3d::UnitZ().cross(resting->axis)));
    }
    return out;
  }
  const Eigen::Matrix3d& R = object.X_WO.rotation();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(R(2, k)) > std::cos(options.max_tilt)) continue;  // the vertical one
    both_ways(angle_of(R.col(k)));
  }
  return out;
}

std::vector<double> GraspAngles(int n) {
  std::vector<double> out;
  for (int i = 0; i < n; ++i) out.push_back(-M_PI / 2 + M_PI * i / std::max(1, n - 1));
  return out;
}

Expected<SideGrasp, std::string> MakeSideGrasp(const SceneObject& object, const Pose& X_WB,
                                               double angle, bool flipped,
                                               const GraspOptions& options) {
  using Result = Expected<SideGrasp, std::string>;
  // Upside down is upright too: the primitives look the same either way up.
  if (AxisTiltOf(object.X_WO.rotation()) > options.max_tilt) {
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
