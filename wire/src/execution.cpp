#include "mrtmp/wire/execution.h"

#include "mrtmp/wire/convert.h"

namespace mrtmp::wire {

namespace {

std::vector<double> Values(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

Eigen::VectorXd Vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void ContactToMsg(const ContactEvent& c, msg::Contact& m) {
  m.body_a(c.body_a);
  m.body_b(c.body_b);
  m.sim_time(c.time);
  m.depth(c.depth);
  ToMsg(c.p_W, m.position());
}

// The robot and request come from the message around the contact.
ContactEvent ContactFromMsg(const msg::Contact& m) {
  ContactEvent c;
  c.body_a = m.body_a().to_string();
  c.body_b = m.body_b().to_string();
  c.time = m.sim_time();
  c.depth = m.depth();
  c.p_W = Vector3FromMsg(m.position());
  return c;
}

constexpr std::size_t kMaxReason = 512;
constexpr std::size_t kMaxContacts = 1024;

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

msg::ExecutionResult EncodeResult(const ExecResult& r) {
  msg::ExecutionResult m;
  m.robot_id(r.robot_id);
  m.agent_epoch(r.epoch);
  m.request_id(r.request_id);
  m.status(r.status == ExecStatus::kDone       ? msg::EXEC_DONE
           : r.status == ExecStatus::kRejected ? msg::EXEC_REJECTED
                                               : msg::EXEC_ABORTED);
  m.reason(r.reason.substr(0, kMaxReason));
  m.execution_time(r.execution_time);
  for (const ContactEvent& c : r.contacts) {
    if (m.contacts().size() >= kMaxContacts) break;
    msg::Contact mc;
    ContactToMsg(c, mc);
    m.contacts().push_back(std::move(mc));
  }
  m.world_version(r.world_version);
  return m;
}

ExecResult DecodeResult(const msg::ExecutionResult& m) {
  ExecResult r;
  r.robot_id = m.robot_id().to_string();
  r.epoch = m.agent_epoch();
  r.request_id = m.request_id();
  r.status = m.status() == msg::EXEC_DONE       ? ExecStatus::kDone
             : m.status() == msg::EXEC_REJECTED ? ExecStatus::kRejected
                                                : ExecStatus::kAborted;
  r.reason = m.reason().to_string();
  r.execution_time = m.execution_time();
  for (const msg::Contact& mc : m.contacts()) {
    ContactEvent c = ContactFromMsg(mc);
    c.robot_id = r.robot_id;
    c.request_id = r.request_id;
    r.contacts.push_back(std::move(c));
  }
  r.world_version = m.world_version();
  return r;
}

msg::CollisionEvent EncodeCollision(const ContactEvent& c) {
  msg::CollisionEvent m;
  m.robot_id(c.robot_id);
  m.request_id(c.request_id);
  ContactToMsg(c, m.contact());
  return m;
}

ContactEvent DecodeCollision(const msg::CollisionEvent& m) {
  ContactEvent c = ContactFromMsg(m.contact());
  c.robot_id = m.robot_id().to_string();
  c.request_id = m.request_id();
  return c;
}

}  // namespace mrtmp::wire
