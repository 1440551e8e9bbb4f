#include "mrtmp/wire/world_state.h"

#include "mrtmp/wire/convert.h"

namespace mrtmp::wire {

msg::ObjectState EncodeObject(const ObjectRecord& r) {
  msg::ObjectState m;
  m.object_id(r.object.id);
  ShapeToMsg(r.object.shape, m.shape());
  m.mass(r.object.mass);
  PoseToMsg(r.object.X_WO, m.pose());
  m.status(EncodeStatus(r.status));
  m.held_by(r.held_by);
  m.safe_slot(r.safe_slot);
  m.is_target(r.is_target);
  m.world_version(r.version);
  return m;
}

ObjectRecord DecodeObject(const msg::ObjectState& m) {
  ObjectRecord r;
  r.object.id = m.object_id().to_string();
  r.object.shape = ShapeFromMsg(m.shape());
  r.object.mass = m.mass();
  r.object.X_WO = PoseFromMsg(m.pose());
  r.status = DecodeStatus(m.status());
  r.held_by = m.held_by().to_string();
  r.safe_slot = m.safe_slot().to_string();
  r.is_target = m.is_target();
  r.version = m.world_version();
  return r;
}

Check CheckObject(const msg::ObjectState& m) {
  if (m.object_id().size() == 0) return Fails("empty object id");
  if (Check c = CheckShape(m.shape()); !c) return c;
  return CheckPose(m.pose());
}

msg::ObjectStatus EncodeStatus(ObjectStatus s) {
  switch (s) {
    case ObjectStatus::kOnTable:
      return msg::OBJECT_ON_TABLE;
    case ObjectStatus::kHeld:
      return msg::OBJECT_HELD;
    case ObjectStatus::kInSafeRegion:
      return msg::OBJECT_IN_SAFE_REGION;
    case ObjectStatus::kFallen:
      return msg::OBJECT_FALLEN;
  }
  return msg::OBJECT_FALLEN;
}

ObjectStatus DecodeStatus(msg::ObjectStatus s) {
  switch (s) {
    case msg::OBJECT_ON_TABLE:
      return ObjectStatus::kOnTable;
    case msg::OBJECT_HELD:
      return ObjectStatus::kHeld;
    case msg::OBJECT_IN_SAFE_REGION:
      return ObjectStatus::kInSafeRegion;
    case msg::OBJECT_FALLEN:
      return ObjectStatus::kFallen;
  }
  return ObjectStatus::kFallen;
}

msg::RobotState EncodeArm(const ArmReport& a) {
  msg::RobotState m;
  m.robot_id(a.robot_id);
  for (const auto& j : a.joint_names) m.joint_names().push_back(j);
  m.positions(a.positions);
  m.velocities(a.velocities);
  m.gripper_width(a.gripper_width);
  m.held_object(a.held_object);
  switch (a.activity) {
    case RobotActivity::kIdle:
      m.activity(msg::ROBOT_IDLE);
      break;
    case RobotActivity::kExecuting:
      m.activity(msg::ROBOT_EXECUTING);
      break;
    case RobotActivity::kStopped:
      m.activity(msg::ROBOT_STOPPED);
      break;
  }
  m.active_request(a.active_request);
  m.world_version(a.world_version);
  m.sim_time(a.sim_time);
  return m;
}

ArmReport DecodeArm(const msg::RobotState& m) {
  ArmReport a;
  a.robot_id = m.robot_id().to_string();
  for (const auto& n : m.joint_names()) a.joint_names.push_back(n.to_string());
  a.positions = m.positions();
  a.velocities = m.velocities();
  a.gripper_width = m.gripper_width();
  a.held_object = m.held_object().to_string();
  a.activity = m.activity() == msg::ROBOT_IDLE        ? RobotActivity::kIdle
               : m.activity() == msg::ROBOT_EXECUTING ? RobotActivity::kExecuting
                                                      : RobotActivity::kStopped;
  a.active_request = m.active_request();
  a.world_version = m.world_version();
  a.sim_time = m.sim_time();
  return a;
}

msg::WorldStatus EncodeClock(const WorldClock& c) {
  msg::WorldStatus m;
  m.world_version(c.world_version);
  m.sim_time(c.sim_time);
  m.time_scale(c.time_scale);
  m.object_count(c.object_count);
  for (const SafeSlotUse& s : c.safe_slots_taken) {
    msg::SafeSlotUse u;
    u.region_id(s.region_id);
    u.slot_id(s.slot_id);
    u.object_id(s.object_id);
    m.safe_slots_taken().push_back(std::move(u));
  }
  return m;
}

WorldClock DecodeClock(const msg::WorldStatus& m) {
  WorldClock c;
  c.world_version = m.world_version();
  c.sim_time = m.sim_time();
  c.time_scale = m.time_scale();
  c.object_count = m.object_count();
  for (const auto& u : m.safe_slots_taken()) {
    c.safe_slots_taken.push_back(
        {u.region_id().to_string(), u.slot_id().to_string(), u.object_id().to_string()});
  }
  return c;
}

}  // namespace mrtmp::wire
