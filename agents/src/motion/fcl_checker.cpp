#include "mrtmp/motion/fcl_checker.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include "mrtmp/common/scene_generator.h"
#include "mrtmp/motion/primitives.h"

namespace mrtmp::motion {

namespace {

// A primitive with its name and, for robot parts, the link it moves with.
struct Part {
  std::string name;
  LinkGeometry geometry;   // kind and sizes; X_LG is the pose in its link (or in W)
  int link = -1;           // -1: static, X_LG is in W
  std::set<int> touching;  // links it may touch (held objects)
  bool other_robot = false;
};

LinkGeometry FromShape(const Shape& s, const Pose& X) {
  LinkGeometry g;
  g.kind = s.kind == Shape::Kind::kBox ? LinkGeometry::Kind::kBox : LinkGeometry::Kind::kCylinder;
  g.box_size = s.box_size;
  g.radius = s.radius;
  g.length = s.length;
  g.X_LG = X;
  return g;
}

// A link's primitives with each capsule written as a cylinder and its two end spheres
// (URDF has no capsule) merged back into one capsule: the same volume, one test.
struct LinkPrimitive {
  LinkGeometry geometry;
  bool capsule = false;
};

// The exact-test description of a primitive (padded), posed at X.
Primitive Describe(const LinkGeometry& g, bool capsule, double padding, const Pose& X) {
  Primitive p;
  p.X_WP = X;
  switch (g.kind) {
    case LinkGeometry::Kind::kBox:
      p.kind = Primitive::Kind::kBox;
      p.half = g.box_size / 2 + Eigen::Vector3d::Constant(padding);
      break;
    case LinkGeometry::Kind::kCylinder:
      p.kind = capsule ? Primitive::Kind::kCapsule : Primitive::Kind::kCylinder;
      p.radius = g.radius + padding;
      p.half_length = capsule ? g.length / 2 : g.length / 2 + padding;
      break;
    case LinkGeometry::Kind::kSphere:
      p.kind = Primitive::Kind::kSphere;
      p.radius = g.radius + padding;
      break;
  }
  return p;
}

std::vector<LinkPrimitive> MergeCapsules(const std::vector<LinkGeometry>& in) {
  std::vector<LinkPrimitive> out;
  std::vector<bool> used(in.size(), false);
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i].kind != LinkGeometry::Kind::kCylinder) continue;
    const Eigen::Vector3d axis = in[i].X_LG.rotation().col(2);
    const Eigen::Vector3d c = in[i].X_LG.translation();
    int ends[2] = {-1, -1};
    for (std::size_t j = 0; j < in.size(); ++j) {
      if (used[j] || in[j].kind != LinkGeometry::Kind::kSphere ||
          std::abs(in[j].radius - in[i].radius) > 1e-9)
        continue;
      for (int e = 0; e < 2; ++e) {
        const Eigen::Vector3d end = c + (e ? 1 : -1) * axis * in[i].length / 2;
        if (ends[e] < 0 && (in[j].X_LG.translation() - end).norm() < 1e-6)
          ends[e] = static_cast<int>(j);
      }
    }
    if (ends[0] < 0 || ends[1] < 0 || ends[0] == ends[1]) continue;
    used[i] = used[ends[0]] = used[ends[1]] = true;
    out.push_back({in[i], true});
  }
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (!used[i]) out.push_back({in[i], false});
  }
  return out;
}

// The FCL shape of a (padded) primitive.
std::shared_ptr<fcl::CollisionGeometryd> MakeFcl(const Primitive& p) {
  switch (p.kind) {
    case Primitive::Kind::kBox:
      return std::make_shared<fcl::Boxd>(2 * p.half.x(), 2 * p.half.y(), 2 * p.half.z());
    case Primitive::Kind::kCapsule:
      return std::make_shared<fcl::Capsuled>(p.radius, 2 * p.half_length);
    case Primitive::Kind::kCylinder:
      return std::make_shared<fcl::Cylinderd>(p.radius, 2 * p.half_length);
    case Primitive::Kind::kSphere:
      return std::make_shared<fcl::Sphered>(p.radius);
  }
  return nullptr;
}

bool Collide(const fcl::CollisionObjectd* a, const fcl::CollisionObjectd* b, double* depth) {
  fcl::CollisionRequestd request;
  request.enable_contact = depth != nullptr;
  request.num_max_contacts = 1;
  fcl::CollisionResultd result;
  fcl::collide(a, b, request, result);
  if (!result.isCollision()) return false;
  if (depth) *depth = result.numContacts() > 0 ? result.getContact(0).penetration_depth : 0;
  return true;
}

}  // namespace

std::vector<Obstacle> SceneObstacles(const Scene& scene) {
  std::vector<Obstacle> out;
  // A table's box hangs below its top surface, along the table's own z.
  for (const auto& t : scene.tables) {
    const Pose X_WTable = t.X_WT * Eigen::Translation3d(0, 0, -t.thickness / 2);
    out.push_back({t.id, Shape::Box(t.size_x, t.size_y, t.thickness), X_WTable});
  }
  for (const auto& o : scene.objects) out.push_back({o.id, o.shape, o.X_WO});
  for (const auto& f : scene.fixtures) out.push_back({f.id, f.shape, f.X_WF});
  return out;
}

bool AllowedCollisions::Allow(const RobotModel& model, const std::string& a, const std::string& b) {
  const int ia = model.LinkIndex(a), ib = model.LinkIndex(b);
  if (ia < 0 || ib < 0) return false;
  Allow(ia, ib);
  return true;
}

struct FclChecker::Impl {
  Pose X_WB;
  FclCheckerOptions options;
  std::vector<Part> statics;   // obstacles and other robots, in W
  std::vector<Part> attached;  // held objects, in their link's frame
  // Built from the parts:
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> static_objects;
  std::vector<Primitive> static_prims;  // the same, for the exact fast tests
  std::vector<Eigen::AlignedBox3d> static_bounds;
  mutable std::vector<int> near;  // scratch: obstacles near the robot
  struct Moving {
    std::string name;
    int link;
    Pose X_LG;
    std::unique_ptr<fcl::CollisionObjectd> object;
    Primitive prim;  // posed by Place
    Eigen::AlignedBox3d bounds;
    std::set<int> touching;
    bool attached = false;
  };
  std::vector<Moving> moving;                   // robot primitives, then held objects
  std::vector<std::pair<int, int>> self_pairs;  // indices into moving

  // Forward kinematics straight into W with fixed-size algebra (the hot path).
  struct Joint {
    int parent = -1;
    ModelJoint::Type type = ModelJoint::Type::kFixed;
    int q = -1;
    double multiplier = 1, offset = 0;
    Eigen::Matrix3d R_PJ;
    Eigen::Vector3d p_PJ, axis;
  };
  std::vector<Joint> chain;  // per link
  std::vector<Eigen::Matrix3d> R_WL;
  std::vector<Eigen::Vector3d> p_WL;

  void BuildKinematics(const RobotModel& model) {
    chain.clear();
    for (const auto& l : model.links()) {
      Joint k;
      k.parent = l.parent;
      if (l.joint >= 0) {
        const ModelJoint& j = model.joints()[l.joint];
        k.type = j.type;
        k.q = j.q_index;
        k.multiplier = j.multiplier;
        k.offset = j.offset;
        k.R_PJ = j.X_PJ.linear();
        k.p_PJ = j.X_PJ.translation();
        k.axis = j.axis;
      }
      chain.push_back(k);
    }
    R_WL.resize(chain.size());
    p_WL.resize(chain.size());
  }

  void BuildStatics() {
    static_objects.clear();
    static_prims.clear();
    static_bounds.clear();
    for (std::size_t i = 0; i < statics.size(); ++i) {
      static_prims.push_back(Describe(statics[i].geometry, false, 0, statics[i].geometry.X_LG));
      static_bounds.push_back(Bounds(static_prims.back()));
      auto obj = std::make_unique<fcl::CollisionObjectd>(MakeFcl(static_prims.back()),
                                                         statics[i].geometry.X_LG);
      obj->computeAABB();
      static_objects.push_back(std::move(obj));
    }
  }

  void BuildMoving(const RobotModel& model, const AllowedCollisions& allowed) {
    moving.clear();
    for (std::size_t l = 0; l < model.links().size(); ++l) {
      for (const auto& p : MergeCapsules(model.links()[l].collisions)) {
        Moving m;
        m.name = model.links()[l].name;
        m.link = static_cast<int>(l);
        m.X_LG = p.geometry.X_LG;
        m.prim = Describe(p.geometry, p.capsule, options.padding, Pose::Identity());
        m.object = std::make_unique<fcl::CollisionObjectd>(MakeFcl(m.prim));
        moving.push_back(std::move(m));
      }
    }
    for (const auto& a : attached) {
      Moving m;
      m.name = a.name;
      m.link = a.link;
      m.X_LG = a.geometry.X_LG;
      m.prim = Describe(a.geometry, false, options.padding, Pose::Identity());
      m.object = std::make_unique<fcl::CollisionObjectd>(MakeFcl(m.prim));
      m.touching = a.touching;
      m.attached = true;
      moving.push_back(std::move(m));
    }
    self_pairs.clear();
    for (std::size_t i = 0; i < moving.size(); ++i) {
      for (std::size_t j = i + 1; j < moving.size(); ++j) {
        const Moving& a = moving[i];
        const Moving& b = moving[j];
        if (a.link == b.link) continue;
        if (!a.attached && !b.attached &&
            (!options.self_collision || allowed.Allowed(a.link, b.link)))
          continue;
        if (a.attached && a.touching.count(b.link)) continue;
        if (b.attached && b.touching.count(a.link)) continue;
        self_pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
      }
    }
  }

  void Place(const Eigen::VectorXd& q) {
    R_WL[0] = X_WB.linear();
    p_WL[0] = X_WB.translation();
    for (std::size_t i = 1; i < chain.size(); ++i) {
      const Joint& k = chain[i];
      const Eigen::Matrix3d& R_WP = R_WL[k.parent];
      Eigen::Matrix3d R = R_WP * k.R_PJ;
      Eigen::Vector3d p = p_WL[k.parent] + R_WP * k.p_PJ;
      if (k.type == ModelJoint::Type::kRevolute) {
        // R * Rot(axis, value), Rodrigues.
        const double v = k.multiplier * q[k.q] + k.offset;
        const double s = std::sin(v), c = std::cos(v);
        const Eigen::Vector3d& a = k.axis;
        Eigen::Matrix3d K;
        K << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
        R = R * (Eigen::Matrix3d::Identity() + s * K + (1 - c) * K * K);
      } else if (k.type == ModelJoint::Type::kPrismatic) {
        p += R * (k.axis * (k.multiplier * q[k.q] + k.offset));
      }
      R_WL[i] = R;
      p_WL[i] = p;
    }
    for (auto& m : moving) {
      const Eigen::Matrix3d& R = R_WL[m.link];
      m.prim.X_WP.linear() = R * m.X_LG.linear();
      m.prim.X_WP.translation() = p_WL[m.link] + R * m.X_LG.translation();
      m.bounds = Bounds(m.prim);
    }
  }

  // The exact fast tests, stopping at the first contact. Obstacles are swept linearly by
  // their bounding boxes: for the tens of obstacles of a table scene that beats a tree.
  bool AnyContact() const {
    // Obstacles near the whole robot first, then each primitive against those.
    Eigen::AlignedBox3d robot;
    for (const auto& m : moving) robot.extend(m.bounds);
    near.clear();
    for (std::size_t k = 0; k < static_prims.size(); ++k) {
      if (robot.intersects(static_bounds[k])) near.push_back(static_cast<int>(k));
    }
    for (const auto& m : moving) {
      for (int k : near) {
        if (!m.bounds.intersects(static_bounds[k])) continue;
        const std::optional<bool> hit = Intersects(m.prim, static_prims[k]);
        if (hit ? *hit : Collide(m, *static_objects[k], nullptr)) return true;
      }
    }
    for (const auto& [i, j] : self_pairs) {
      if (!moving[i].bounds.intersects(moving[j].bounds)) continue;
      const std::optional<bool> hit = Intersects(moving[i].prim, moving[j].prim);
      if (hit ? *hit : Collide(moving[i], moving[j], nullptr)) return true;
    }
    return false;
  }

  // Every contact, with FCL's penetration depth (for reports, not for speed).
  void AllContacts(std::vector<CollisionPair>& out) const {
    double depth = 0;
    for (const auto& m : moving) {
      for (std::size_t k = 0; k < static_prims.size(); ++k) {
        if (m.bounds.intersects(static_bounds[k]) && Collide(m, *static_objects[k], &depth)) {
          out.push_back({m.name, statics[k].name, depth});
        }
      }
    }
    for (const auto& [i, j] : self_pairs) {
      if (moving[i].bounds.intersects(moving[j].bounds) && Collide(moving[i], moving[j], &depth)) {
        out.push_back({moving[i].name, moving[j].name, depth});
      }
    }
  }

  // FCL's answer for a moving primitive against an object.
  static bool Collide(const Moving& m, const fcl::CollisionObjectd& other, double* depth) {
    m.object->setTransform(m.prim.X_WP);
    m.object->computeAABB();
    return motion::Collide(m.object.get(), &other, depth);
  }
  static bool Collide(const Moving& a, const Moving& b, double* depth) {
    b.object->setTransform(b.prim.X_WP);
    b.object->computeAABB();
    return Collide(a, *b.object, depth);
  }
};

AllowedCollisions AllowedCollisions::Default(const RobotModel& model, double padding) {
  AllowedCollisions allowed;
  const auto& links = model.links();
  const auto has_geometry = [&](int l) { return !links[l].collisions.empty(); };
  // The nearest ancestor with geometry, and the coordinates that move a link relative to it.
  std::vector<int> anchor(links.size(), -1);
  std::vector<std::set<int>> coordinates(links.size());
  for (std::size_t l = 1; l < links.size(); ++l) {
    int p = links[l].parent;
    const auto& j = model.joints()[links[l].joint];
    coordinates[l] = has_geometry(p) ? std::set<int>{} : coordinates[p];
    if (j.q_index >= 0) coordinates[l].insert(j.q_index);
    anchor[l] = has_geometry(p) ? p : anchor[p];
  }
  for (std::size_t l = 1; l < links.size(); ++l) {
    if (!has_geometry(l) || anchor[l] < 0) continue;
    allowed.Allow(static_cast<int>(l), anchor[l]);
    // Siblings under one anchor moved by the same single coordinate (gripper fingers).
    for (std::size_t k = l + 1; k < links.size(); ++k) {
      if (has_geometry(k) && anchor[k] == anchor[l] && coordinates[k] == coordinates[l] &&
          coordinates[l].size() == 1) {
        allowed.Allow(static_cast<int>(l), static_cast<int>(k));
      }
    }
  }
  // Pairs in contact in nearly every configuration touch by construction.
  constexpr int kSamples = 300;
  auto shared = std::make_shared<const RobotModel>(model);
  FclCheckerOptions probe_options;
  probe_options.padding = padding;
  FclChecker probe(shared, Pose::Identity(), {}, probe_options, &allowed);
  std::map<std::pair<std::string, std::string>, int> counts;
  SeededRandom rng(7);
  Eigen::VectorXd q(model.num_q());
  for (int s = 0; s < kSamples; ++s) {
    for (int i = 0; i < model.num_q(); ++i) q[i] = rng.Uniform(model.lower()[i], model.upper()[i]);
    std::set<std::pair<std::string, std::string>> seen;
    for (const auto& c : probe.Collisions(q)) seen.insert(std::minmax(c.a, c.b));
    for (const auto& p : seen) ++counts[p];
  }
  for (const auto& [pair, n] : counts) {
    if (n >= kSamples * 95 / 100) allowed.Allow(model, pair.first, pair.second);
  }
  // And the pairs the robot's SRDF disables (checked against the URDF when it was read).
  if (const auto& srdf = model.description().srdf) {
    for (const auto& p : srdf->disabled) allowed.Allow(model, p.link1, p.link2);
  }
  return allowed;
}

std::vector<std::pair<std::string, std::string>> AllowedCollisions::Names(
    const RobotModel& model) const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [a, b] : pairs_) out.emplace_back(model.links()[a].name, model.links()[b].name);
  return out;
}

FclChecker::FclChecker(std::shared_ptr<const RobotModel> model, const Pose& X_WB,
                       std::vector<Obstacle> obstacles, FclCheckerOptions options,
                       const AllowedCollisions* allowed)
    : impl_(std::make_unique<Impl>()), model_(std::move(model)) {
  allowed_ = allowed ? *allowed : AllowedCollisions::Default(*model_, options.padding);
  impl_->X_WB = X_WB;
  impl_->options = options;
  impl_->BuildKinematics(*model_);
  SetObstacles(std::move(obstacles));
  impl_->BuildMoving(*model_, allowed_);
}

FclChecker::FclChecker(const FclChecker& other)
    : WorldChecker(),
      impl_(std::make_unique<Impl>()),
      model_(other.model_),
      allowed_(other.allowed_),
      check_limits_(other.check_limits_) {
  impl_->X_WB = other.impl_->X_WB;
  impl_->options = other.impl_->options;
  impl_->statics = other.impl_->statics;
  impl_->attached = other.impl_->attached;
  impl_->BuildKinematics(*model_);
  impl_->BuildStatics();
  impl_->BuildMoving(*model_, allowed_);
}

FclChecker::~FclChecker() = default;

int FclChecker::num_q() const { return model_->num_q(); }

std::unique_ptr<CollisionChecker> FclChecker::Clone() const {
  return std::make_unique<FclChecker>(*this);
}

void FclChecker::SetObstacles(std::vector<Obstacle> obstacles) {
  // Keep other robots' parts; replace the obstacles.
  auto& statics = impl_->statics;
  statics.erase(
      std::remove_if(statics.begin(), statics.end(), [](const Part& p) { return !p.other_robot; }),
      statics.end());
  for (const auto& o : obstacles)
    statics.push_back({o.id, FromShape(o.shape, o.X_WO), -1, {}, false});
  impl_->BuildStatics();
}

void FclChecker::AddRobotObstacle(const std::string& name, const RobotModel& model,
                                  const Pose& X_WB, const Eigen::VectorXd& q) {
  auto& statics = impl_->statics;
  const std::string prefix = name + "/";
  statics.erase(
      std::remove_if(statics.begin(), statics.end(),
                     [&](const Part& p) { return p.other_robot && p.name.rfind(prefix, 0) == 0; }),
      statics.end());
  std::vector<Pose> X_BL;
  model.ForwardKinematics(q, X_BL);
  for (std::size_t l = 0; l < model.links().size(); ++l) {
    for (auto g : model.links()[l].collisions) {
      g.X_LG = X_WB * X_BL[l] * g.X_LG;
      impl_->statics.push_back({name + "/" + model.links()[l].name, g, -1, {}, true});
    }
  }
  impl_->BuildStatics();
}

void FclChecker::Attach(const std::string& id, const Shape& shape, const std::string& link,
                        const Pose& X_LO, const std::vector<std::string>& touching) {
  const int l = model_->LinkIndex(link);
  if (l < 0) throw std::invalid_argument("FclChecker::Attach: no link " + link);
  Part p{id, FromShape(shape, X_LO), l, {}, false};
  for (const auto& t : touching) {
    const int k = model_->LinkIndex(t);
    if (k < 0) throw std::invalid_argument("FclChecker::Attach: no link " + t);
    p.touching.insert(k);
  }
  Detach(id);
  impl_->attached.push_back(p);
  impl_->BuildMoving(*model_, allowed_);
}

void FclChecker::Detach(const std::string& id) {
  auto& a = impl_->attached;
  a.erase(std::remove_if(a.begin(), a.end(), [&](const Part& p) { return p.name == id; }), a.end());
  impl_->BuildMoving(*model_, allowed_);
}

bool FclChecker::IsStateValid(const Eigen::VectorXd& q) const {
  ++checks_;
  if (q.size() != model_->num_q() || !q.allFinite()) return false;
  if (check_limits_ && !model_->WithinLimits(q)) return false;
  impl_->Place(q);
  return !impl_->AnyContact();
}

Eigen::VectorXd FclChecker::MotionRadii() const {
  Eigen::VectorXd radii = model_->MotionRadii();
  for (const auto& a : impl_->attached) {
    const LinkGeometry& g = a.geometry;
    GrowMotionRadii(*model_, a.link,
                    g.X_LG.translation().norm() + BoundingRadius(g) + impl_->options.padding, radii);
  }
  return radii;
}

std::vector<std::pair<std::string, Pose>> FclChecker::PlacedPrimitives(
    const Eigen::VectorXd& q) const {
  impl_->Place(q);
  std::vector<std::pair<std::string, Pose>> out;
  for (const auto& m : impl_->moving) out.emplace_back(m.name, m.prim.X_WP);
  return out;
}

std::vector<CollisionPair> FclChecker::Collisions(const Eigen::VectorXd& q) const {
  std::vector<CollisionPair> out;
  if (q.size() != model_->num_q() || !q.allFinite()) return out;
  impl_->Place(q);
  impl_->AllContacts(out);
  return out;
}

}  // namespace mrtmp::motion
