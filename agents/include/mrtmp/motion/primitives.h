#pragma once

/// @file
/// Exact intersection tests between the primitives robots and scenes are made of, in
/// closed form or by a bounded 1-D convex search, faster than general GJK: sphere,
/// capsule (a segment with a radius), box and cylinder. Boxes against cylinders and
/// cylinders against cylinders are left to GJK (Intersects returns nullopt).

#include <optional>

#include <Eigen/Geometry>

#include "mrtmp/common/geometry.h"

namespace mrtmp::motion {

struct Primitive {
  enum class Kind { kSphere, kCapsule, kBox, kCylinder };
  Kind kind = Kind::kSphere;
  Eigen::Vector3d half = Eigen::Vector3d::Zero();  ///< box: half sides
  double radius = 0;                               ///< sphere, capsule, cylinder
  double half_length = 0;                          ///< capsule, cylinder: along z
  Pose X_WP = Pose::Identity();                    ///< centre and orientation in W
};

/// True when the two primitives touch or overlap; nullopt for pairs it does not handle.
/// Searches along segments stop within 1e-7 m.
std::optional<bool> Intersects(const Primitive& a, const Primitive& b);

/// The primitive's axis-aligned bounding box in W.
Eigen::AlignedBox3d Bounds(const Primitive& p);

/// Distance from a point to a primitive's solid (0 inside).
double PointDistance(const Primitive& p, const Eigen::Vector3d& x);

/// Smallest distance between two segments [p0, p1] and [q0, q1].
double SegmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                              const Eigen::Vector3d& q1);

}  // namespace mrtmp::motion
