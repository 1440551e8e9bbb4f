#pragma once

/// @file
/// Spheres that cover a robot's collision geometry, made from its URDF primitives when
/// the robot loads (as VAMP approximates a robot by spheres, but computed, not tuned by
/// hand): the fast checker (sphere_checker.h) tests them instead of the primitives.
///
/// Every point of a primitive lies inside some sphere (no false free), and every point
/// of a sphere lies within `overshoot` of the primitive (no contact reported farther
/// than that from the real geometry). A capsule (a cylinder with a sphere of its radius
/// at each end, as the URDFs write them) becomes spheres on its axis; a sphere stays
/// itself; boxes and other cylinders are split into cells, each covered by one sphere,
/// finer near the surface, until every sphere's overshoot bound is within the limit.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mrtmp/common/robot_model.h"
#include "mrtmp/common/scene.h"

namespace mrtmp::motion {

/// A sphere in some frame; `overshoot` bounds how far its points reach beyond the
/// primitive it covers.
struct CoverSphere {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double radius = 0;
  double overshoot = 0;
};

/// Spheres covering one primitive, in the primitive's parent frame (g.X_LG applied),
/// each within `max_overshoot` of it. Throws ConfigError when that would take more
/// than 4096 spheres (an overshoot too small for the primitive's size).
std::vector<CoverSphere> CoverGeometry(const LinkGeometry& g, double max_overshoot);

/// The same for a scene shape (a held object) at X_FS in a frame F.
std::vector<CoverSphere> CoverShape(const Shape& shape, const Pose& X_FS, double max_overshoot);

/// Spheres on the segment a-b covering the capsule of radius r about it.
std::vector<CoverSphere> CoverCapsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                      double r, double max_overshoot);

/// A robot's spheres, by link. Immutable; safe to share between threads.
class SphereModel {
 public:
  /// Covers every collision element of every link of `model`.
  SphereModel(const RobotModel& model, double max_overshoot = 0.005);

  /// Spheres of link l in its frame L.
  const std::vector<CoverSphere>& link(int l) const { return links_[l]; }
  int num_links() const { return static_cast<int>(links_.size()); }
  int size() const;
  /// The largest overshoot of any sphere (m).
  double worst_overshoot() const;
  double max_overshoot() const { return max_overshoot_; }
  /// "N spheres, worst overshoot X mm: link a n, link b m, ...".
  std::string Report(const RobotModel& model) const;

 private:
  std::vector<std::vector<CoverSphere>> links_;
  double max_overshoot_ = 0;
};

}  // namespace mrtmp::motion
