#include "mrtmp/common/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mrtmp {

Pose MakePose(const Eigen::Vector3d& p, double roll, double pitch, double yaw) {
  Pose X = Pose::Identity();
  X.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = p;
  return X;
}

Pose MakePose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Pose X = Pose::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = p;
  return X;
}

Eigen::Vector3d RollPitchYaw(const Eigen::Matrix3d& R) {
  // R = Rz(y) Ry(p) Rx(r); pitch from the (2,0) entry, guarded at the singularity.
  const double sp = std::clamp(-R(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sp);
  double roll, yaw;
  if (std::abs(sp) < 1.0 - 1e-12) {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  } else {
    roll = 0.0;
    yaw = std::atan2(-R(0, 1), R(1, 1));
  }
  return {roll, pitch, yaw};
}

double Yaw(const Pose& X) { return RollPitchYaw(X.rotation())(2); }

double TiltOf(const Eigen::Matrix3d& R) { return std::acos(std::clamp(R(2, 2), -1.0, 1.0)); }

double AxisTiltOf(const Eigen::Matrix3d& R) {
  return std::acos(std::clamp(std::abs(R(2, 2)), 0.0, 1.0));
}

namespace {

// Projects a polygon onto an axis.
void Project(const Polygon2& poly, const Eigen::Vector2d& axis, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (const auto& v : poly) {
    const double d = v.dot(axis);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
}

// True when some edge normal of `poly` separates the two polygons by at least -tolerance.
bool HasSeparatingAxis(const Polygon2& poly, const Polygon2& other, double tolerance) {
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - poly[i];
    if (e.squaredNorm() < 1e-24) continue;
    const Eigen::Vector2d n = Eigen::Vector2d(-e.y(), e.x()).normalized();
    double a_lo, a_hi, b_lo, b_hi;
    Project(poly, n, a_lo, a_hi);
    Project(other, n, b_lo, b_hi);
    if (a_hi - tolerance <= b_lo || b_hi - tolerance <= a_lo) return true;
  }
  return false;
}

}  // namespace

Polygon2 ConvexHull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (points.size() < 3) return points;
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  // Andrew's monotone chain.
  Polygon2 hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], points[i - 1]) <= 0) --k;
    hull[k++] = points[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

bool ConvexPolygonsOverlap(const Polygon2& a, const Polygon2& b, double tolerance) {
  if (a.empty() || b.empty()) return false;
  return !HasSeparatingAxis(a, b, tolerance) && !HasSeparatingAxis(b, a, tolerance);
}

bool PointInConvexPolygon(const Polygon2& polygon, const Eigen::Vector2d& p) {
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d e = polygon[(i + 1) % polygon.size()] - polygon[i];
    const Eigen::Vector2d d = p - polygon[i];
    if (e.x() * d.y() - e.y() * d.x() < -1e-12) return false;
  }
  return true;
}

double PolygonArea(const Polygon2& polygon) {
  double twice = 0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const auto& a = polygon[i];
    const auto& b = polygon[(i + 1) % polygon.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return std::abs(twice) / 2;
}

Polygon2 RectangleFootprint(const Pose& X, double half_x, double half_y) {
  std::vector<Eigen::Vector2d> corners;
  for (const auto& c : {Eigen::Vector3d(-half_x, -half_y, 0), Eigen::Vector3d(half_x, -half_y, 0),
                        Eigen::Vector3d(half_x, half_y, 0), Eigen::Vector3d(-half_x, half_y, 0)}) {
    corners.push_back((X * c).head<2>());
  }
  return ConvexHull(std::move(corners));
}

Polygon2 CircleFootprint(const Eigen::Vector2d& centre, double radius, int sides) {
  // Circumscribed polygon: vertices at radius / cos(pi / n) contain the circle.
  const double r = radius / std::cos(M_PI / sides);
  Polygon2 out;
  for (int i = 0; i < sides; ++i) {
    const double a = 2 * M_PI * i / sides;
    out.push_back(centre + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return out;
}

}  // namespace mrtmp
