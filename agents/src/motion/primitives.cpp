#include "mrtmp/motion/primitives.h"

#include <algorithm>
#include <cmath>

namespace mrtmp::motion {

namespace {

using Kind = Primitive::Kind;

// Ends of a capsule's segment, in W.
void Segment(const Primitive& c, Eigen::Vector3d& a, Eigen::Vector3d& b) {
  const Eigen::Vector3d axis = c.X_WP.rotation().col(2) * c.half_length;
  a = c.X_WP.translation() - axis;
  b = c.X_WP.translation() + axis;
}

// The solid's distance to x, for a box or a cylinder, in the solid's own frame.
double LocalDistance(const Primitive& p, const Eigen::Vector3d& x) {
  if (p.kind == Kind::kBox) {
    const Eigen::Vector3d outside = (x.cwiseAbs() - p.half).cwiseMax(0.0);
    return outside.norm();
  }
  // Cylinder along z.
  const double radial = std::max(0.0, std::hypot(x.x(), x.y()) - p.radius);
  const double axial = std::max(0.0, std::abs(x.z()) - p.half_length);
  return std::hypot(radial, axial);
}

// Whether a segment comes within `reach` of a convex solid. The distance from a point
// moving along the segment to the solid is convex in the parameter and changes by at most
// the segment's length per unit of it: golden-section search with that Lipschitz bound,
// stopping as soon as a point is within reach or the bound says none can be (or the
// bracket is below 1e-7 m).
bool SegmentWithin(const Primitive& solid, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double reach) {
  const Eigen::Matrix3d Rt = solid.X_WP.linear().transpose();
  const Eigen::Vector3d& c = solid.X_WP.translation();
  const Eigen::Vector3d la = Rt * (a - c), lb = Rt * (b - c);
  const Eigen::Vector3d d = lb - la;
  const double length = d.norm();
  const auto f = [&](double t) { return LocalDistance(solid, la + t * d); };
  const double fm = f(0.5);
  if (fm <= reach) return true;
  if (fm - length / 2 > reach) return false;  // no point of the segment is closer
  if (f(0) <= reach || f(1) <= reach) return true;
  double lo = 0, hi = 1;
  constexpr double kPhi = 0.6180339887498949;
  double x1 = hi - kPhi * (hi - lo), x2 = lo + kPhi * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  while ((hi - lo) * length > 1e-7) {
    if (std::min(f1, f2) <= reach) return true;
    if (std::min(f1, f2) - length * (hi - lo) > reach) return false;
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kPhi * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kPhi * (hi - lo);
      f2 = f(x2);
    }
  }
  return std::min(f1, f2) <= reach;
}

// Separating-axis test of two boxes.
bool BoxBox(const Primitive& a, const Primitive& b) {
  const Eigen::Matrix3d& Ra = a.X_WP.rotation();
  const Eigen::Matrix3d& Rb = b.X_WP.rotation();
  const Eigen::Matrix3d R = Ra.transpose() * Rb;  // b's axes in a's frame
  const Eigen::Vector3d t = Ra.transpose() * (b.X_WP.translation() - a.X_WP.translation());
  Eigen::Matrix3d AbsR = R.cwiseAbs().array() + 1e-12;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(t[i]) > a.half[i] + AbsR.row(i).dot(b.half)) return false;
  }
  for (int j = 0; j < 3; ++j) {
    if (std::abs(t.dot(R.col(j))) > AbsR.col(j).dot(a.half) + b.half[j]) return false;
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = a.half[i1] * AbsR(i2, j) + a.half[i2] * AbsR(i1, j);
      const double rb = b.half[j1] * AbsR(i, j2) + b.half[j2] * AbsR(i, j1);
      if (std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j)) > ra + rb) return false;
    }
  }
  return true;
}

}  // namespace

double SegmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                              const Eigen::Vector3d& q1) {
  // Closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9).
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s, t;
  constexpr double kEps = 1e-18;
  if (a <= kEps && e <= kEps) return r.norm();
  if (a <= kEps) {
    s = 0;
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      t = 0;
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

Eigen::AlignedBox3d Bounds(const Primitive& p) {
  const Eigen::Matrix3d& R = p.X_WP.rotation();
  const Eigen::Vector3d c = p.X_WP.translation();
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  switch (p.kind) {
    case Kind::kSphere: e.setConstant(p.radius); break;
    case Kind::kCapsule: e = R.col(2).cwiseAbs() * p.half_length + Eigen::Vector3d::Constant(p.radius); break;
    case Kind::kBox: e = R.cwiseAbs() * p.half; break;
    case Kind::kCylinder:
      // Axis extent plus the rim disc's extent along each world axis.
      for (int k = 0; k < 3; ++k) {
        e[k] = std::abs(R(k, 2)) * p.half_length + p.radius * std::sqrt(std::max(0.0, 1 - R(k, 2) * R(k, 2)));
      }
      break;
  }
  return {c - e, c + e};
}

double PointDistance(const Primitive& p, const Eigen::Vector3d& x) {
  switch (p.kind) {
    case Kind::kSphere: return std::max(0.0, (x - p.X_WP.translation()).norm() - p.radius);
    case Kind::kCapsule: {
      Eigen::Vector3d a, b;
      Segment(p, a, b);
      return std::max(0.0, SegmentSegmentDistance(x, x, a, b) - p.radius);
    }
    case Kind::kBox:
    case Kind::kCylinder: return LocalDistance(p, p.X_WP.linear().transpose() * (x - p.X_WP.translation()));
  }
  return 0;
}

std::optional<bool> Intersects(const Primitive& a, const Primitive& b) {
  // Order the pair: round ones (sphere, capsule) first.
  const bool a_round = a.kind == Kind::kSphere || a.kind == Kind::kCapsule;
  const bool b_round = b.kind == Kind::kSphere || b.kind == Kind::kCapsule;
  if (!a_round && b_round) return Intersects(b, a);
  if (a_round) {
    Eigen::Vector3d a0 = a.X_WP.translation(), a1 = a0;
    if (a.kind == Kind::kCapsule) Segment(a, a0, a1);
    if (b_round) {
      Eigen::Vector3d b0 = b.X_WP.translation(), b1 = b0;
      if (b.kind == Kind::kCapsule) Segment(b, b0, b1);
      return SegmentSegmentDistance(a0, a1, b0, b1) <= a.radius + b.radius;
    }
    // Against a box or a cylinder.
    return a.kind == Kind::kSphere ? PointDistance(b, a0) <= a.radius : SegmentWithin(b, a0, a1, a.radius);
  }
  if (a.kind == Kind::kBox && b.kind == Kind::kBox) return BoxBox(a, b);
  return std::nullopt;
}

}  // namespace mrtmp::motion
