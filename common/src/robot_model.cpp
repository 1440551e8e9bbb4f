#include "mrtmp/common/robot_model.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "mrtmp/common/error.h"

namespace mrtmp {

namespace {

Pose ToPose(const urdf::Pose& p) {
  const Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  return MakePose({p.position.x, p.position.y, p.position.z}, q);
}

}  // namespace

double BoundingRadius(const LinkGeometry& g) {
  switch (g.kind) {
    case LinkGeometry::Kind::kBox:
      return g.box_size.norm() / 2;
    case LinkGeometry::Kind::kCylinder:
      return std::hypot(g.radius, g.length / 2);
    case LinkGeometry::Kind::kSphere:
      return g.radius;
  }
  return 0;
}

RobotModel::RobotModel(const RobotDescription& description) : description_(description) {
  const auto& model = *description.model;
  std::map<std::string, int> q_of;
  for (std::size_t i = 0; i < description.joints.size(); ++i) q_of[description.joints[i].name] = i;

  // Depth-first from the root, so that parents come before their children.
  std::function<void(const urdf::LinkConstSharedPtr&, int, int)> add = [&](const auto& link,
                                                                           int parent, int joint) {
    ModelLink l;
    l.name = link->name;
    l.parent = parent;
    l.joint = joint;
    for (const auto& c : link->collision_array) {
      if (!c || !c->geometry) continue;
      LinkGeometry g;
      g.X_LG = ToPose(c->origin);
      const std::string field = "link '" + link->name + "' collision";
      switch (c->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& b = static_cast<const urdf::Box&>(*c->geometry);
          g.kind = LinkGeometry::Kind::kBox;
          g.box_size = {b.dim.x, b.dim.y, b.dim.z};
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cy = static_cast<const urdf::Cylinder&>(*c->geometry);
          g.kind = LinkGeometry::Kind::kCylinder;
          g.radius = cy.radius;
          g.length = cy.length;
          break;
        }
        case urdf::Geometry::SPHERE: {
          g.kind = LinkGeometry::Kind::kSphere;
          g.radius = static_cast<const urdf::Sphere&>(*c->geometry).radius;
          break;
        }
        default:
          throw ConfigError(description.source, field, "mesh",
                            "meshes are not supported: use boxes, cylinders and spheres");
      }
      l.collisions.push_back(g);
    }
    const int index = static_cast<int>(links_.size());
    links_.push_back(l);
    for (const auto& uj : link->child_joints) {
      ModelJoint j;
      j.name = uj->name;
      j.parent_link = index;
      j.X_PJ = ToPose(uj->parent_to_joint_origin_transform);
      j.axis = Eigen::Vector3d(uj->axis.x, uj->axis.y, uj->axis.z);
      if (uj->type == urdf::Joint::REVOLUTE || uj->type == urdf::Joint::CONTINUOUS) {
        j.type = ModelJoint::Type::kRevolute;
      } else if (uj->type == urdf::Joint::PRISMATIC) {
        j.type = ModelJoint::Type::kPrismatic;
      }
      if (j.type != ModelJoint::Type::kFixed) {
        if (j.axis.norm() < 1e-9) {
          throw ConfigError(description.source, "joint '" + j.name + "' axis", "0 0 0",
                            "must not be zero");
        }
        j.axis.normalize();
        if (uj->mimic) {
          j.q_index = q_of.at(uj->mimic->joint_name);
          j.multiplier = uj->mimic->multiplier;
          j.offset = uj->mimic->offset;
        } else {
          j.q_index = q_of.at(j.name);
        }
      }
      const int joint_index = static_cast<int>(joints_.size());
      joints_.push_back(j);
      joints_[joint_index].child_link = static_cast<int>(links_.size());
      add(model.getLink(uj->child_link_name), index, joint_index);
    }
  };
  add(model.getRoot(), -1, -1);

  const int n = num_q();
  // Motion radii: for every moving joint, the farthest any geometry below it can be from
  // the joint's origin (link offsets, prismatic travel and primitive extents, by the
  // triangle inequality), so a rotation by d moves no point farther than radius * d.
  motion_radii_ = Eigen::VectorXd::Zero(n);
  const auto extent = [](const LinkGeometry& g) {
    return g.X_LG.translation().norm() + BoundingRadius(g);
  };
  // Depth-first over a subtree, accumulating the distance bound from its joint.
  std::function<double(int, double)> farthest = [&](int link, double d) {
    double best = 0;
    for (const auto& g : links_[link].collisions) best = std::max(best, d + extent(g));
    for (const auto& child : joints_) {
      if (child.parent_link != link) continue;
      double travel = 0;
      if (child.type == ModelJoint::Type::kPrismatic && child.q_index >= 0) {
        const auto& dj = description_.joints[child.q_index];
        travel = std::abs(child.multiplier) * std::max(std::abs(dj.lower), std::abs(dj.upper)) +
                 std::abs(child.offset);
      }
      best =
          std::max(best, farthest(child.child_link, d + child.X_PJ.translation().norm() + travel));
    }
    return best;
  };
  for (std::size_t ji = 0; ji < joints_.size(); ++ji) {
    const ModelJoint& j = joints_[ji];
    if (j.q_index < 0) continue;
    const double contribution = j.type == ModelJoint::Type::kPrismatic
                                    ? std::abs(j.multiplier)
                                    : std::abs(j.multiplier) * farthest(j.child_link, 0);
    motion_radii_[j.q_index] += contribution;
  }
  // Reach: links hung from the root by fixed joints have one pose; below the moving joints
  // those hang from, the same distance bound as above.
  std::vector<Pose> X_BF(links_.size(), Pose::Identity());
  std::vector<bool> fixed(links_.size(), false);
  for (std::size_t i = 0; i < links_.size(); ++i) {
    const ModelLink& l = links_[i];
    if (l.parent < 0) {
      fixed[i] = true;
    } else if (fixed[l.parent] && joints_[l.joint].type == ModelJoint::Type::kFixed) {
      fixed[i] = true;
      X_BF[i] = X_BF[l.parent] * joints_[l.joint].X_PJ;
    }
  }
  std::vector<const ModelJoint*> first;
  for (const auto& j : joints_) {
    if (j.type != ModelJoint::Type::kFixed && fixed[j.parent_link]) first.push_back(&j);
  }
  if (first.size() == 1 && first[0]->type == ModelJoint::Type::kRevolute) {
    reach_.p_B = (X_BF[first[0]->parent_link] * first[0]->X_PJ).translation();
  }
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (!fixed[i]) continue;
    for (const auto& g : links_[i].collisions) {
      reach_.radius = std::max(
          reach_.radius, (X_BF[i] * g.X_LG.translation() - reach_.p_B).norm() + BoundingRadius(g));
    }
  }
  for (const ModelJoint* j : first) {
    double travel = 0;
    if (j->type == ModelJoint::Type::kPrismatic) {
      const auto& dj = description_.joints[j->q_index];
      travel = std::abs(j->multiplier) * std::max(std::abs(dj.lower), std::abs(dj.upper)) +
               std::abs(j->offset);
    }
    const Eigen::Vector3d o = (X_BF[j->parent_link] * j->X_PJ).translation();
    reach_.radius =
        std::max(reach_.radius, (o - reach_.p_B).norm() + travel + farthest(j->child_link, 0));
  }
  lower_.resize(n);
  upper_.resize(n);
  velocity_.resize(n);
  for (int i = 0; i < n; ++i) {
    lower_[i] = description.joints[i].lower;
    upper_[i] = description.joints[i].upper;
    velocity_[i] = description.joints[i].velocity;
  }
}

int RobotModel::LinkIndex(const std::string& name) const {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

bool RobotModel::WithinLimits(const Eigen::VectorXd& q, double tolerance) const {
  if (q.size() != num_q() || !q.allFinite()) return false;
  return ((q.array() >= lower_.array() - tolerance) && (q.array() <= upper_.array() + tolerance))
      .all();
}

Pose RobotModel::JointMotion(const ModelJoint& j, const Eigen::VectorXd& q) const {
  Pose M = Pose::Identity();
  if (j.type == ModelJoint::Type::kFixed) return M;
  const double value = j.multiplier * q[j.q_index] + j.offset;
  if (j.type == ModelJoint::Type::kRevolute) {
    M.linear() = Eigen::AngleAxisd(value, j.axis).toRotationMatrix();
  } else {
    M.translation() = value * j.axis;
  }
  return M;
}

void RobotModel::ForwardKinematics(const Eigen::VectorXd& q, std::vector<Pose>& X_BL) const {
  X_BL.resize(links_.size());
  for (std::size_t i = 0; i < links_.size(); ++i) {
    const ModelLink& l = links_[i];
    if (l.parent < 0) {
      X_BL[i] = Pose::Identity();
      continue;
    }
    const ModelJoint& j = joints_[l.joint];
    X_BL[i] = X_BL[l.parent] * j.X_PJ * JointMotion(j, q);
  }
}

Pose RobotModel::LinkPose(const Eigen::VectorXd& q, int link) const {
  Pose X = Pose::Identity();
  for (int i : Chain(link)) {
    const ModelLink& l = links_[i];
    if (l.parent >= 0) X = X * joints_[l.joint].X_PJ * JointMotion(joints_[l.joint], q);
  }
  return X;
}

std::vector<int> RobotModel::Chain(int link) const {
  std::vector<int> chain;
  for (int i = link; i >= 0; i = links_[i].parent) chain.push_back(i);
  return {chain.rbegin(), chain.rend()};
}

Eigen::Matrix<double, 6, Eigen::Dynamic> RobotModel::Jacobian(const Eigen::VectorXd& q, int link,
                                                              const Eigen::Vector3d& p_L,
                                                              Pose* X_BL) const {
  Eigen::Matrix<double, 6, Eigen::Dynamic> J =
      Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, num_q());
  const std::vector<int> chain = Chain(link);
  // Joint frames along the chain, then each joint's contribution at the point.
  Pose X = Pose::Identity();
  std::vector<std::pair<const ModelJoint*, Pose>> frames;
  for (int i : chain) {
    const ModelLink& l = links_[i];
    if (l.parent < 0) continue;
    const ModelJoint& j = joints_[l.joint];
    const Pose X_BJ = X * j.X_PJ;
    frames.emplace_back(&j, X_BJ);
    X = X_BJ * JointMotion(j, q);
  }
  if (X_BL) *X_BL = X;
  const Eigen::Vector3d p_B = X * p_L;
  for (const auto& [j, X_BJ] : frames) {
    if (j->type == ModelJoint::Type::kFixed) continue;
    const Eigen::Vector3d z = X_BJ.rotation() * j->axis;
    if (j->type == ModelJoint::Type::kRevolute) {
      J.block<3, 1>(0, j->q_index) += j->multiplier * z;
      J.block<3, 1>(3, j->q_index) += j->multiplier * z.cross(p_B - X_BJ.translation());
    } else {
      J.block<3, 1>(3, j->q_index) += j->multiplier * z;
    }
  }
  return J;
}

}  // namespace mrtmp
