#pragma once

/// @file
/// Conversions between the model (Eigen, Shape) and message fields, and checks of
/// received fields: the field-level part of mrtmp::wire (scene_info.h builds whole
/// messages from them). Templates over the generated message types, relying only on
/// their field names (the IDL contract). Checks pass a valid field, else say why not.

#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "mrtmp/common/error.h"
#include "mrtmp/common/geometry.h"
#include "mrtmp/common/scene.h"

namespace mrtmp::wire {

template <class MsgVector3>
void ToMsg(const Eigen::Vector3d& v, MsgVector3& out) {
  out.x(v.x());
  out.y(v.y());
  out.z(v.z());
}

template <class MsgVector3>
Eigen::Vector3d Vector3FromMsg(const MsgVector3& m) {
  return {m.x(), m.y(), m.z()};
}

template <class MsgPose>
void PoseToMsg(const Pose& X, MsgPose& out) {
  ToMsg(X.translation(), out.position());
  const Eigen::Quaterniond q(X.rotation());
  out.orientation().w(q.w());
  out.orientation().x(q.x());
  out.orientation().y(q.y());
  out.orientation().z(q.z());
}

template <class MsgPose>
Pose PoseFromMsg(const MsgPose& m) {
  const auto& o = m.orientation();
  return MakePose(Vector3FromMsg(m.position()), Eigen::Quaterniond(o.w(), o.x(), o.y(), o.z()));
}

/// msg::ShapeKind values, in IDL order.
inline constexpr int kMsgShapeBox = 0;
inline constexpr int kMsgShapeCylinder = 1;

template <class MsgShape>
void ShapeToMsg(const Shape& s, MsgShape& out) {
  using Kind = std::remove_reference_t<decltype(out.kind())>;
  out.kind(static_cast<Kind>(s.kind == Shape::Kind::kBox ? kMsgShapeBox : kMsgShapeCylinder));
  ToMsg(s.box_size, out.box_size());
  out.radius(s.radius);
  out.length(s.length);
}

/// Throws ConfigError (source "message") for an unknown shape kind.
template <class MsgShape>
Shape ShapeFromMsg(const MsgShape& m) {
  const int kind = static_cast<int>(m.kind());
  if (kind == kMsgShapeBox) {
    const auto v = Vector3FromMsg(m.box_size());
    return Shape::Box(v.x(), v.y(), v.z());
  }
  if (kind == kMsgShapeCylinder) return Shape::Cylinder(m.radius(), m.length());
  throw ConfigError("message", "shape.kind", std::to_string(kind), "unknown shape kind");
}

template <class MsgTable>
void TableToMsg(const Table& t, MsgTable& out) {
  out.id(t.id);
  PoseToMsg(t.X_WT, out.pose());
  out.size_x(t.size_x);
  out.size_y(t.size_y);
  out.thickness(t.thickness);
}

/// The tables of a SceneInfo message (its `tables`).
template <class MsgSceneInfo>
std::vector<Table> TablesFromMsg(const MsgSceneInfo& info) {
  std::vector<Table> out;
  for (const auto& m : info.tables()) {
    Table t;
    t.id = m.id().to_string();
    t.X_WT = PoseFromMsg(m.pose());
    t.size_x = m.size_x();
    t.size_y = m.size_y();
    t.thickness = m.thickness();
    out.push_back(std::move(t));
  }
  return out;
}

/// A sequence of bounded message strings as std::strings.
inline std::vector<std::string> Strings(const auto& sequence) {
  std::vector<std::string> out;
  for (const auto& s : sequence) out.push_back(s.to_string());
  return out;
}

/// A pose with finite numbers and a unit quaternion (within 1e-3).
template <class MsgPose>
Check CheckPose(const MsgPose& m) {
  const auto& p = m.position();
  const auto& q = m.orientation();
  for (double v : {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()}) {
    if (!std::isfinite(v)) return Fails("pose has a NaN or infinite number");
  }
  const double norm = std::sqrt(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z());
  if (std::abs(norm - 1) > 1e-3) return Fails("pose orientation is not a unit quaternion");
  return Ok{};
}

/// A known shape kind with finite, positive sizes.
template <class MsgShape>
Check CheckShape(const MsgShape& m) {
  const int kind = static_cast<int>(m.kind());
  if (kind == kMsgShapeBox) {
    const auto& b = m.box_size();
    for (double v : {b.x(), b.y(), b.z()}) {
      if (!(v > 0) || !std::isfinite(v)) return Fails("box sides must be finite and positive");
    }
    return Ok{};
  }
  if (kind == kMsgShapeCylinder) {
    if (!(m.radius() > 0) || !(m.length() > 0) || !std::isfinite(m.radius()) ||
        !std::isfinite(m.length())) {
      return Fails("cylinder radius and length must be finite and positive");
    }
    return Ok{};
  }
  return Fails("unknown shape kind " + std::to_string(kind));
}

/// A message an agent writes about its own robot: the robot id is set and is the sender.
template <class Msg>
Check CheckOwnRobot(const Msg& m) {
  if (m.robot_id().size() == 0) return Fails("empty robot id");
  if (m.robot_id() != m.header().sender()) return Fails("robot id differs from the sender");
  return Ok{};
}

}  // namespace mrtmp::wire
