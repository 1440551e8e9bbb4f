#include "mrtmp/motion/sphere_model.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include <fmt/format.h>

#include "mrtmp/common/error.h"

namespace mrtmp::motion {
namespace {

constexpr std::size_t kMaxSpheres = 4096;

// A cell of a primitive, split until one sphere covers it within the overshoot. The
// sphere's overshoot is at most its radius less the depth of its centre inside the
// (convex) primitive: the primitive holds the ball of that depth about the centre.
// A uniform grid of n[0] x n[1] x n[2] cells, one sphere per cell: the fewest cells whose
// spheres all stay within the overshoot.
std::vector<CoverSphere> CoverBox(const Eigen::Vector3d& half, double max_overshoot,
                                  const char* what) {
  const auto spheres = [&](const Eigen::Vector3i& n) {
    std::vector<CoverSphere> out;
    const Eigen::Vector3d cell = (2 * half).cwiseQuotient(n.cast<double>());
    const double rho = cell.norm() / 2;
    for (int i = 0; i < n[0]; ++i) {
      for (int j = 0; j < n[1]; ++j) {
        for (int k = 0; k < n[2]; ++k) {
          const Eigen::Vector3d c =
              -half + cell.cwiseProduct(Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5));
          const double depth = (half - c.cwiseAbs()).minCoeff();
          out.push_back({c, rho, std::max(0.0, rho - depth)});
        }
      }
    }
    return out;
  };
  const auto worst = [](const std::vector<CoverSphere>& s) {
    double w = 0;
    for (const auto& x : s) w = std::max(w, x.overshoot);
    return w;
  };
  std::vector<CoverSphere> best;
  // Cells no thinner than needed: the count along an axis grows until its cells are at
  // most a few overshoots long.
  const Eigen::Vector3i most =
      (2 * half / max_overshoot).array().ceil().cast<int>().cwiseMax(1).cwiseMin(64);
  for (int i = 1; i <= most[0]; ++i) {
    for (int j = 1; j <= most[1]; ++j) {
      for (int k = 1; k <= most[2]; ++k) {
        if (!best.empty() && static_cast<std::size_t>(i) * j * k >= best.size()) break;
        if (static_cast<std::size_t>(i) * j * k > kMaxSpheres) break;
        auto s = spheres({i, j, k});
        if (worst(s) <= max_overshoot) best = std::move(s);
      }
    }
  }
  if (best.empty()) {
    throw ConfigError("sphere model", what, fmt::format("{} m", max_overshoot),
                      "more than 4096 spheres would be needed for this overshoot");
  }
  return best;
}

// A polar cell of a cylinder about z: radii r0..r1, angles t0..t1, heights z0..z1.
struct PolarCell {
  double r0, r1, t0, t1, z0, z1;
};

std::vector<CoverSphere> CoverCylinder(double radius, double length, double max_overshoot,
                                       const char* what) {
  std::vector<CoverSphere> out;
  const double h = length / 2;
  std::deque<PolarCell> cells{{0, radius, 0, 2 * M_PI, -h, h}};
  while (!cells.empty()) {
    const PolarCell c = cells.front();
    cells.pop_front();
    const double zc = (c.z0 + c.z1) / 2, dz = (c.z1 - c.z0) / 2;
    const bool ring = c.t1 - c.t0 > M_PI + 1e-9;  // a full ring: centred on the axis
    Eigen::Vector3d centre(0, 0, zc);
    double rho;
    if (ring) {
      rho = std::hypot(c.r1, dz);
    } else {
      // On a sector of at most half a turn the farthest points are its corners.
      const double rc = (c.r0 + c.r1) / 2, tc = (c.t0 + c.t1) / 2;
      centre.head<2>() = rc * Eigen::Vector2d(std::cos(tc), std::sin(tc));
      rho = 0;
      for (double r : {c.r0, c.r1}) {
        for (double t : {c.t0, c.t1}) {
          const Eigen::Vector2d p = r * Eigen::Vector2d(std::cos(t), std::sin(t));
          rho = std::max(rho, std::hypot((p - centre.head<2>()).norm(), dz));
        }
      }
    }
    const double depth = std::min(radius - centre.head<2>().norm(), h - std::abs(zc));
    if (rho - depth <= max_overshoot) {
      out.push_back({centre, rho, std::max(0.0, rho - depth)});
      if (out.size() > kMaxSpheres) break;
      continue;
    }
    const double radial = c.r1 - c.r0, arc = c.r1 * (c.t1 - c.t0), axial = c.z1 - c.z0;
    PolarCell a = c, b = c;
    if (axial >= radial && axial >= arc) {
      a.z1 = b.z0 = zc;
    } else if (arc >= radial) {
      a.t1 = b.t0 = (c.t0 + c.t1) / 2;
    } else {
      a.r1 = b.r0 = (c.r0 + c.r1) / 2;
    }
    cells.push_back(a);
    cells.push_back(b);
  }
  if (out.size() > kMaxSpheres) {
    throw ConfigError("sphere model", what, fmt::format("{} m", max_overshoot),
                      "more than 4096 spheres would be needed for this overshoot");
  }
  return out;
}

std::vector<CoverSphere> Placed(std::vector<CoverSphere> spheres, const Pose& X) {
  for (auto& s : spheres) s.p = X * s.p;
  return spheres;
}

}  // namespace

std::vector<CoverSphere> CoverCapsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                      double r, double max_overshoot) {
  const double length = (b - a).norm();
  if (length < 1e-9) return {{a, r, 0}};
  // Centres h apart cover the capsule with radius sqrt(r^2 + (h/2)^2).
  const double half_gap = std::sqrt(std::pow(r + max_overshoot, 2) - r * r);
  const int n = std::max(2, static_cast<int>(std::ceil(length / (2 * half_gap - 1e-12))) + 1);
  const double h = length / (n - 1);
  const double radius = std::hypot(r, h / 2);
  std::vector<CoverSphere> out;
  for (int i = 0; i < n; ++i) out.push_back({a + (b - a) * (double(i) / (n - 1)), radius, radius - r});
  return out;
}

std::vector<CoverSphere> CoverGeometry(const LinkGeometry& g, double max_overshoot) {
  switch (g.kind) {
    case LinkGeometry::Kind::kSphere:
      return {{g.X_LG.translation(), g.radius, 0}};
    case LinkGeometry::Kind::kBox:
      return Placed(CoverBox(g.box_size / 2, max_overshoot, "box"), g.X_LG);
    case LinkGeometry::Kind::kCylinder:
      return Placed(CoverCylinder(g.radius, g.length, max_overshoot, "cylinder"), g.X_LG);
  }
  return {};
}

std::vector<CoverSphere> CoverShape(const Shape& shape, const Pose& X_FS, double max_overshoot) {
  LinkGeometry g;
  g.X_LG = X_FS;
  if (shape.kind == Shape::Kind::kBox) {
    g.kind = LinkGeometry::Kind::kBox;
    g.box_size = shape.box_size;
  } else {
    g.kind = LinkGeometry::Kind::kCylinder;
    g.radius = shape.radius;
    g.length = shape.length;
  }
  return CoverGeometry(g, max_overshoot);
}

SphereModel::SphereModel(const RobotModel& model, double max_overshoot)
    : max_overshoot_(max_overshoot) {
  if (!(max_overshoot > 0)) {
    throw ConfigError("sphere model", "max_overshoot", fmt::format("{}", max_overshoot),
                      "must be positive");
  }
  for (const ModelLink& link : model.links()) {
    std::vector<CoverSphere> spheres;
    const auto& gs = link.collisions;
    std::vector<bool> used(gs.size(), false);
    // Capsules as the URDFs write them: a cylinder and a sphere of its radius at each end.
    for (std::size_t i = 0; i < gs.size(); ++i) {
      if (gs[i].kind != LinkGeometry::Kind::kCylinder) continue;
      const Eigen::Vector3d a = gs[i].X_LG * Eigen::Vector3d(0, 0, -gs[i].length / 2);
      const Eigen::Vector3d b = gs[i].X_LG * Eigen::Vector3d(0, 0, gs[i].length / 2);
      std::vector<std::size_t> ends;
      for (std::size_t j = 0; j < gs.size(); ++j) {
        if (used[j] || gs[j].kind != LinkGeometry::Kind::kSphere ||
            std::abs(gs[j].radius - gs[i].radius) > 1e-9)
          continue;
        const Eigen::Vector3d p = gs[j].X_LG.translation();
        if ((p - a).norm() < 1e-6 || (p - b).norm() < 1e-6) ends.push_back(j);
      }
      if (ends.size() != 2) continue;
      used[i] = used[ends[0]] = used[ends[1]] = true;
      // The spheres' own centres: the cylinder's ends carry its rotation's rounding.
      const auto c = CoverCapsule(gs[ends[0]].X_LG.translation(), gs[ends[1]].X_LG.translation(),
                                  gs[i].radius, max_overshoot);
      spheres.insert(spheres.end(), c.begin(), c.end());
    }
    for (std::size_t i = 0; i < gs.size(); ++i) {
      if (used[i]) continue;
      const auto c = CoverGeometry(gs[i], max_overshoot);
      spheres.insert(spheres.end(), c.begin(), c.end());
    }
    links_.push_back(std::move(spheres));
  }
}

int SphereModel::size() const {
  int n = 0;
  for (const auto& l : links_) n += static_cast<int>(l.size());
  return n;
}

double SphereModel::worst_overshoot() const {
  double w = 0;
  for (const auto& l : links_)
    for (const auto& s : l) w = std::max(w, s.overshoot);
  return w;
}

std::string SphereModel::Report(const RobotModel& model) const {
  std::string s = fmt::format("{} spheres, worst overshoot {:.1f} mm (limit {:.1f}):", size(),
                              worst_overshoot() * 1e3, max_overshoot_ * 1e3);
  for (int l = 0; l < num_links(); ++l) {
    if (!links_[l].empty()) s += fmt::format(" {} {}", model.links()[l].name, links_[l].size());
  }
  return s;
}

}  // namespace mrtmp::motion
