#include "mrtmp/wire/motion_claims.h"

#include <cmath>

namespace mrtmp::wire {

namespace {

msg::ClaimRef RefMsg(const ClaimRef& r) {
  msg::ClaimRef m;
  m.robot_id(r.robot);
  m.agent_epoch(r.epoch);
  m.request_id(r.request);
  return m;
}

ClaimRef RefFromMsg(const msg::ClaimRef& m) {
  return {m.robot_id().to_string(), m.agent_epoch(), m.request_id()};
}

}  // namespace

msg::MotionReservation EncodeClaim(const MotionClaim& c) {
  msg::MotionReservation m;
  m.robot_id(c.ref.robot);
  m.agent_epoch(c.ref.epoch);
  m.request_id(c.ref.request);
  m.lamport_stamp(c.stamp);
  m.released(c.released);
  m.executing(c.executing);
  m.valid_from(c.valid_from);
  m.valid_until(c.valid_until);
  m.world_version(c.world_version);
  for (const auto& b : c.boxes) {
    msg::Aabb a;
    a.min().x(b.min().x());
    a.min().y(b.min().y());
    a.min().z(b.min().z());
    a.max().x(b.max().x());
    a.max().y(b.max().y());
    a.max().z(b.max().z());
    m.swept_volume().push_back(a);
  }
  return m;
}

MotionClaim DecodeClaim(const msg::MotionReservation& m) {
  MotionClaim c;
  c.ref = {m.robot_id().to_string(), m.agent_epoch(), m.request_id()};
  c.stamp = m.lamport_stamp();
  c.released = m.released();
  c.executing = m.executing();
  c.valid_from = m.valid_from();
  c.valid_until = m.valid_until();
  c.world_version = m.world_version();
  for (const auto& b : m.swept_volume()) {
    c.boxes.emplace_back(Eigen::Vector3d(b.min().x(), b.min().y(), b.min().z()),
                         Eigen::Vector3d(b.max().x(), b.max().y(), b.max().z()));
  }
  return c;
}

Check CheckClaim(const msg::MotionReservation& m) {
  for (const auto& b : m.swept_volume()) {
    for (double v : {b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z()})
      if (!std::isfinite(v)) return Fails("a swept-volume box is not finite");
  }
  return Ok{};
}

msg::MotionGrants EncodeGrants(const MotionGrants& g) {
  msg::MotionGrants m;
  m.robot_id(g.robot);
  m.agent_epoch(g.epoch);
  m.lamport_clock(g.clock);
  for (const auto& r : g.grants) m.grants().push_back(RefMsg(r));
  return m;
}

MotionGrants DecodeGrants(const msg::MotionGrants& m) {
  MotionGrants g;
  g.robot = m.robot_id().to_string();
  g.epoch = m.agent_epoch();
  g.clock = m.lamport_clock();
  for (const auto& r : m.grants()) g.grants.push_back(RefFromMsg(r));
  return g;
}

}  // namespace mrtmp::wire
