#include "mrtmp/wire/execution.h"

namespace mrtmp::wire {

namespace {

std::vector<double> Values(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

Eigen::VectorXd Vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace

msg::TrajectoryCommand EncodeCommand(const ArmCommand& a) {
  msg::TrajectoryCommand c;
  c.robot_id(a.robot_id);
  c.agent_epoch(a.epoch);
  c.request_id(a.request_id);
  c.world_version(a.world_version);
  for (const auto& n : a.joint_names) c.joint_names().push_back(n);
  for (const JointWaypoint& j : a.waypoints) {
    msg::JointWaypoint w;
    w.time_from_start(j.time);
    w.positions(Values(j.q));
    w.velocities(Values(j.qd));
    w.accelerations(Values(j.qdd));
    c.waypoints().push_back(std::move(w));
  }
  for (const GripperStep& g : a.gripper) {
    msg::GripperAction m;
    m.time_from_start(g.time);
    m.kind(g.close ? msg::GRIPPER_CLOSE : msg::GRIPPER_OPEN);
    m.width(g.width);
    m.object_id(g.object_id);
    c.gripper_actions().push_back(std::move(m));
  }
  return c;
}

ArmCommand DecodeCommand(const msg::TrajectoryCommand& c) {
  ArmCommand a;
  a.robot_id = c.robot_id().to_string();
  a.epoch = c.agent_epoch();
  a.request_id = c.request_id();
  a.world_version = c.world_version();
  for (const auto& n : c.joint_names()) a.joint_names.push_back(n.to_string());
  for (const auto& w : c.waypoints()) {
    a.waypoints.push_back(
        {w.time_from_start(), Vector(w.positions()), Vector(w.velocities()), Vector(w.accelerations())});
  }
  for (const auto& g : c.gripper_actions()) {
    a.gripper.push_back({g.time_from_start(), g.kind() == msg::GRIPPER_CLOSE, g.width(),
                         g.object_id().to_string()});
  }
  return a;
}

}  // namespace mrtmp::wire
