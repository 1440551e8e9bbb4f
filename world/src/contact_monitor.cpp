#include "contact_monitor.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

namespace mrtmp::world::internal {

namespace {

std::shared_ptr<fcl::CollisionGeometryd> MakeFcl(const Shape& s) {
  if (s.kind == Shape::Kind::kBox) {
    return std::make_shared<fcl::Boxd>(s.box_size.x(), s.box_size.y(), s.box_size.z());
  }
  return std::make_shared<fcl::Cylinderd>(s.radius, s.length);
}

std::shared_ptr<fcl::CollisionGeometryd> MakeFcl(const LinkGeometry& g) {
  switch (g.kind) {
    case LinkGeometry::Kind::kBox:
      return std::make_shared<fcl::Boxd>(g.box_size.x(), g.box_size.y(), g.box_size.z());
    case LinkGeometry::Kind::kCylinder:
      return std::make_shared<fcl::Cylinderd>(g.radius, g.length);
    case LinkGeometry::Kind::kSphere:
      return std::make_shared<fcl::Sphered>(g.radius);
  }
  return nullptr;
}

// Depth of the contact between two placed objects, or a negative value when apart.
double Collide(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b,
               Eigen::Vector3d* p_W) {
  fcl::CollisionRequestd request(1, true);
  fcl::CollisionResultd result;
  fcl::collide(&a, &b, request, result);
  if (!result.isCollision()) return -1;
  const auto& c = result.getContact(0);
  *p_W = c.pos;
  return std::max(0.0, c.penetration_depth);
}

struct Element {
  int link = 0;
  Pose X_LG = Pose::Identity();
  double bound = 0;
  std::unique_ptr<fcl::CollisionObjectd> object;
};

}  // namespace

double ShapeWidthAlong(const Shape& shape, const Pose& X_WO, const Eigen::Vector3d& u_W) {
  const Eigen::Vector3d u_O = X_WO.linear().transpose() * u_W;
  if (shape.kind == Shape::Kind::kBox) return u_O.cwiseAbs().dot(shape.box_size);
  const double c = std::min(1.0, std::abs(u_O.z()));
  return 2 * shape.radius * std::sqrt(1 - c * c) + shape.length * c;
}

double BoundingRadius(const Shape& shape) {
  if (shape.kind == Shape::Kind::kBox) return shape.box_size.norm() / 2;
  return std::hypot(shape.radius, shape.length / 2);
}

struct ContactMonitor::Impl {
  const Scene* scene = nullptr;
  std::vector<std::string> robot_ids;
  std::vector<const RobotModel*> models;
  // Per arm: its elements, and per link whether any actuated joint moves it (links fixed
  // to the base rest on the table by design).
  std::vector<std::vector<Element>> elements;
  std::vector<std::vector<bool>> moving_link;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<double> object_bounds;
  struct TableBody {
    std::string id;
    std::unique_ptr<fcl::CollisionObjectd> object;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double bound = 0;
  };
  std::vector<TableBody> tables;
  double table_top = 0;  // every table's (scene validation)
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> fixtures;
  std::vector<Eigen::Vector3d> fixture_centres;
  std::vector<double> fixture_bounds;

  std::string LinkName(int arm, int link) const {
    return robot_ids[arm] + "/" + models[arm]->links()[link].name;
  }
};

ContactMonitor::ContactMonitor(const Scene& scene, const std::vector<const RobotModel*>& models,
                               std::vector<std::string> robot_ids)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.scene = &scene;
  m.robot_ids = std::move(robot_ids);
  m.models = models;
  for (const RobotModel* model : models) {
    std::vector<Element> elements;
    std::vector<bool> moving(model->links().size(), false);
    for (std::size_t l = 0; l < model->links().size(); ++l) {
      const ModelLink& link = model->links()[l];
      if (link.parent >= 0) {
        moving[l] =
            moving[link.parent] || model->joints()[link.joint].type != ModelJoint::Type::kFixed;
      }
      for (const auto& g : link.collisions) {
        Element e;
        e.link = static_cast<int>(l);
        e.X_LG = g.X_LG;
        e.bound = BoundingRadius(g);
        e.object = std::make_unique<fcl::CollisionObjectd>(MakeFcl(g));
        elements.push_back(std::move(e));
      }
    }
    m.elements.push_back(std::move(elements));
    m.moving_link.push_back(std::move(moving));
  }
  for (const auto& o : scene.objects) {
    m.objects.push_back(std::make_unique<fcl::CollisionObjectd>(MakeFcl(o.shape)));
    m.object_bounds.push_back(BoundingRadius(o.shape));
  }
  for (const Table& t : scene.tables) {
    const Pose X_WTc = t.X_WT * Eigen::Translation3d(0, 0, -t.thickness / 2);
    m.tables.push_back({t.id,
                        std::make_unique<fcl::CollisionObjectd>(
                            std::make_shared<fcl::Boxd>(t.size_x, t.size_y, t.thickness), X_WTc),
                        X_WTc.translation(),
                        Eigen::Vector3d(t.size_x, t.size_y, t.thickness).norm() / 2});
  }
  m.table_top = scene.TableTop();
  for (const auto& f : scene.fixtures) {
    m.fixtures.push_back(std::make_unique<fcl::CollisionObjectd>(MakeFcl(f.shape), f.X_WF));
    m.fixture_centres.push_back(f.X_WF.translation());
    m.fixture_bounds.push_back(BoundingRadius(f.shape));
  }
}

ContactMonitor::~ContactMonitor() = default;

bool ContactMonitor::ArmTouchesObject(int arm, const std::vector<Pose>& X_WL, int o,
                                      const Pose& X_WO) const {
  const Impl& m = *impl_;
  m.objects[o]->setTransform(X_WO);
  Eigen::Vector3d p;
  for (const Element& e : m.elements[arm]) {
    const Pose X_WG = X_WL[e.link] * e.X_LG;
    if ((X_WG.translation() - X_WO.translation()).norm() > e.bound + m.object_bounds[o]) continue;
    e.object->setTransform(X_WG);
    if (Collide(*e.object, *m.objects[o], &p) >= 0) return true;
  }
  return false;
}

bool ContactMonitor::ObjectOverlapsBox(int o, const Pose& X_WO, const Eigen::Vector3d& size,
                                       const Pose& X_WBox) const {
  fcl::CollisionObjectd box(std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z()), X_WBox);
  impl_->objects[o]->setTransform(X_WO);
  Eigen::Vector3d p;
  return Collide(*impl_->objects[o], box, &p) >= 0;
}

std::vector<Touch> ContactMonitor::Check(const std::vector<MonitoredArm>& arms,
                                         const std::vector<Pose>& X_WO,
                                         const std::vector<bool>& ignore,
                                         double held_table_depth) const {
  const Impl& m = *impl_;
  // The deepest touch per pair of bodies.
  std::map<std::pair<std::string, std::string>, Touch> touches;
  const auto add = [&](Touch t) {
    auto key = std::make_pair(t.body_a, t.body_b);
    auto it = touches.find(key);
    if (it == touches.end()) {
      touches.emplace(std::move(key), std::move(t));
    } else if (t.depth > it->second.depth) {
      it->second = std::move(t);
    }
  };
  const auto near = [](const Eigen::Vector3d& a, double ra, const Eigen::Vector3d& b, double rb) {
    return (a - b).squaredNorm() <= (ra + rb) * (ra + rb);
  };
  for (std::size_t o = 0; o < m.objects.size(); ++o) m.objects[o]->setTransform(X_WO[o]);

  // Place every arm element.
  std::vector<std::vector<Eigen::Vector3d>> centres(arms.size());
  for (std::size_t a = 0; a < arms.size(); ++a) {
    for (const Element& e : m.elements[a]) {
      const Pose X_WG = (*arms[a].X_WL)[e.link] * e.X_LG;
      e.object->setTransform(X_WG);
      centres[a].push_back(X_WG.translation());
    }
  }
  const auto held_by_other = [&](std::size_t a, int o) {
    for (std::size_t b = 0; b < arms.size(); ++b) {
      if (b != a && arms[b].held == o) return true;
    }
    return false;
  };
  const auto exempt = [&](std::size_t a, int o) {
    return arms[a].held == o ||
           std::find(arms[a].exempt.begin(), arms[a].exempt.end(), o) != arms[a].exempt.end();
  };
  Eigen::Vector3d p;
  for (std::size_t a = 0; a < arms.size(); ++a) {
    const auto& els = m.elements[a];
    for (std::size_t i = 0; i < els.size(); ++i) {
      const Element& e = els[i];
      const std::string name = m.LinkName(static_cast<int>(a), e.link);
      // Arm - object (an object another arm holds included).
      for (std::size_t o = 0; o < m.objects.size(); ++o) {
        // An object another arm holds: its own section below reports the touch.
        if (ignore[o] || exempt(a, static_cast<int>(o)) || held_by_other(a, static_cast<int>(o)))
          continue;
        if (!near(centres[a][i], e.bound, X_WO[o].translation(), m.object_bounds[o])) continue;
        const double d = Collide(*e.object, *m.objects[o], &p);
        if (d >= 0)
          add({static_cast<int>(a), -1, static_cast<int>(o), name, m.scene->objects[o].id, d, p});
      }
      // Arm - arm.
      for (std::size_t b = a + 1; b < arms.size(); ++b) {
        const auto& other = m.elements[b];
        for (std::size_t j = 0; j < other.size(); ++j) {
          if (!near(centres[a][i], e.bound, centres[b][j], other[j].bound)) continue;
          const double d = Collide(*e.object, *other[j].object, &p);
          if (d >= 0) {
            add({static_cast<int>(a), static_cast<int>(b), -1, name,
                 m.LinkName(static_cast<int>(b), other[j].link), d, p});
          }
        }
      }
      // Arm - table and fixtures, except the links fixed to the base.
      if (!m.moving_link[a][e.link]) continue;
      // Nothing above the table's top can touch it.
      for (const auto& t : m.tables) {
        if (centres[a][i].z() - e.bound > m.table_top ||
            !near(centres[a][i], e.bound, t.centre, t.bound))
          continue;
        const double d = Collide(*e.object, *t.object, &p);
        if (d >= 0) add({static_cast<int>(a), -1, -1, name, t.id, d, p});
      }
      for (std::size_t f = 0; f < m.fixtures.size(); ++f) {
        if (!near(centres[a][i], e.bound, m.fixture_centres[f], m.fixture_bounds[f])) continue;
        const double d = Collide(*e.object, *m.fixtures[f], &p);
        if (d >= 0) add({static_cast<int>(a), -1, -1, name, m.scene->fixtures[f].id, d, p});
      }
    }
    // What the arm holds, against everything but the arm.
    const int h = arms[a].held;
    if (h < 0) continue;
    const std::string held_name = m.scene->objects[h].id;
    const Eigen::Vector3d hc = X_WO[h].translation();
    const double hb = m.object_bounds[h];
    for (std::size_t o = 0; o < m.objects.size(); ++o) {
      if (static_cast<int>(o) == h || ignore[o] || exempt(a, static_cast<int>(o))) continue;
      if (!near(hc, hb, X_WO[o].translation(), m.object_bounds[o])) continue;
      const double d = Collide(*m.objects[h], *m.objects[o], &p);
      if (d >= 0)
        add({static_cast<int>(a), -1, static_cast<int>(o), held_name, m.scene->objects[o].id, d,
             p});
    }
    for (std::size_t b = 0; b < arms.size(); ++b) {
      if (b == a) continue;
      for (std::size_t j = 0; j < m.elements[b].size(); ++j) {
        const Element& e = m.elements[b][j];
        if (!near(hc, hb, centres[b][j], e.bound)) continue;
        const double d = Collide(*m.objects[h], *e.object, &p);
        if (d >= 0) {
          add({static_cast<int>(a), static_cast<int>(b), -1, held_name,
               m.LinkName(static_cast<int>(b), e.link), d, p});
        }
      }
    }
    for (const auto& t : m.tables) {
      if (hc.z() - hb > m.table_top || !near(hc, hb, t.centre, t.bound)) continue;
      const double d = Collide(*m.objects[h], *t.object, &p);
      if (d > held_table_depth + arms[a].held_sink)
        add({static_cast<int>(a), -1, -1, held_name, t.id, d, p});
    }
    for (std::size_t f = 0; f < m.fixtures.size(); ++f) {
      if (!near(hc, hb, m.fixture_centres[f], m.fixture_bounds[f])) continue;
      const double d = Collide(*m.objects[h], *m.fixtures[f], &p);
      if (d >= 0) add({static_cast<int>(a), -1, -1, held_name, m.scene->fixtures[f].id, d, p});
    }
  }
  std::vector<Touch> out;
  for (auto& [key, t] : touches) out.push_back(std::move(t));
  return out;
}

}  // namespace mrtmp::world::internal
