#pragma once

/// @file
/// Geometry helpers. Poses follow Drake's monogram notation: X_AB is the pose of
/// frame B measured in frame A; p_AB is the position of B's origin in A.

#include <array>
#include <vector>

#include <Eigen/Geometry>

namespace mrtmp {

using Pose = Eigen::Isometry3d;

/// A pose from a position and roll-pitch-yaw angles (rad), R = Rz(yaw) Ry(pitch) Rx(roll).
Pose MakePose(const Eigen::Vector3d& p, double roll, double pitch, double yaw);

/// A pose from a position and a unit quaternion.
Pose MakePose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q);

/// Roll, pitch and yaw of a rotation, the inverse of MakePose's convention.
Eigen::Vector3d RollPitchYaw(const Eigen::Matrix3d& R);

/// Yaw of a pose about W's z axis.
double Yaw(const Pose& X);

/// Smallest angle between the z axes of two rotations (rad).
double TiltOf(const Eigen::Matrix3d& R);
/// The angle (rad) between the line of a frame's z axis and the vertical, in [0, pi/2]:
/// upright and upside down alike, as for a cylinder or a box, which look the same either
/// way up.
double AxisTiltOf(const Eigen::Matrix3d& R);

/// A convex polygon in the xy plane, counter-clockwise.
using Polygon2 = std::vector<Eigen::Vector2d>;

/// The convex hull of points, counter-clockwise, without collinear points.
Polygon2 ConvexHull(std::vector<Eigen::Vector2d> points);

/// True when two convex polygons overlap by more than `tolerance` (separating axis test).
bool ConvexPolygonsOverlap(const Polygon2& a, const Polygon2& b, double tolerance = 0.0);

/// True when point p lies inside the convex polygon (boundary included).
bool PointInConvexPolygon(const Polygon2& polygon, const Eigen::Vector2d& p);

/// Area of a simple polygon.
double PolygonArea(const Polygon2& polygon);

/// The rectangle [-hx, hx] x [-hy, hy] of frame X's xy plane, projected onto W's xy plane
/// (counter-clockwise).
Polygon2 RectangleFootprint(const Pose& X, double half_x, double half_y);

/// A circle approximated by a regular polygon that contains it (n sides).
Polygon2 CircleFootprint(const Eigen::Vector2d& centre, double radius, int sides = 16);

}  // namespace mrtmp
