#include "mrtmp/wire/allocation.h"

#include "mrtmp/wire/convert.h"

namespace mrtmp::wire {

msg::TargetAnnouncement EncodeAnnouncement(const RoundAnnouncement& a) {
  msg::TargetAnnouncement m;
  m.round_id(a.round);
  for (const auto& t : a.targets) m.target_ids().push_back(t);
  for (const auto& r : a.robots) m.robot_ids().push_back(r);
  m.bid_timeout(a.bid_timeout);
  m.cell_id(a.cell);
  return m;
}

RoundAnnouncement DecodeAnnouncement(const msg::TargetAnnouncement& m) {
  RoundAnnouncement a;
  a.round = m.round_id();
  a.targets = Strings(m.target_ids());
  a.robots = Strings(m.robot_ids());
  a.bid_timeout = m.bid_timeout();
  a.cell = m.cell_id().to_string();
  return a;
}

msg::Bid EncodeBid(const ObstacleBid& b) {
  msg::Bid m;
  m.round_id(b.round);
  m.robot_id(b.robot);
  m.agent_epoch(b.agent_epoch);
  m.target_id(b.target);
  m.feasible(b.feasible);
  m.alpha(b.alpha);
  m.beta(b.beta);
  for (const auto& o : b.obstacles) m.obstacle_ids().push_back(o);
  for (std::size_t k = 0; k < b.triangle.size() && k < 3; ++k) {
    msg::Point2 q;
    q.x(b.triangle[k].x());
    q.y(b.triangle[k].y());
    m.triangle().push_back(q);
  }
  m.inflation(b.inflation);
  m.reason(b.reason.substr(0, 256));
  return m;
}

ObstacleBid DecodeBid(const msg::Bid& m) {
  ObstacleBid b;
  b.round = m.round_id();
  b.robot = m.robot_id().to_string();
  b.agent_epoch = m.agent_epoch();
  b.target = m.target_id().to_string();
  b.feasible = m.feasible();
  b.alpha = m.alpha();
  b.beta = m.beta();
  b.obstacles = Strings(m.obstacle_ids());
  for (const auto& p : m.triangle()) b.triangle.emplace_back(p.x(), p.y());
  b.inflation = m.inflation();
  b.reason = m.reason().to_string();
  return b;
}

msg::AssignmentSet EncodeAssignment(const AssignmentSet& set) {
  msg::AssignmentSet m;
  m.round_id(set.round);
  m.allocation_epoch(set.epoch);
  m.mode(set.mode);
  for (const AssignmentItem& i : set.items) {
    msg::AssignmentItem item;
    item.target_id(i.target);
    item.robot_id(i.robot);
    item.order(i.order);
    item.kind(i.kind == AssignmentItem::Kind::kClear ? msg::ASSIGN_CLEAR_OBSTACLES
                                                     : msg::ASSIGN_PICK_TARGET);
    for (const auto& o : i.objects) item.objects().push_back(o);
    item.utility(i.utility);
    item.allocation_epoch(i.epoch);
    m.items().push_back(std::move(item));
  }
  for (const auto& t : set.unallocatable) m.unallocatable().push_back(t);
  return m;
}

AssignmentSet DecodeAssignment(const msg::AssignmentSet& m) {
  AssignmentSet set;
  set.round = m.round_id();
  set.epoch = m.allocation_epoch();
  set.mode = m.mode().to_string();
  for (const auto& i : m.items()) {
    AssignmentItem item;
    item.target = i.target_id().to_string();
    item.robot = i.robot_id().to_string();
    item.order = i.order();
    item.kind = i.kind() == msg::ASSIGN_CLEAR_OBSTACLES ? AssignmentItem::Kind::kClear
                                                        : AssignmentItem::Kind::kPick;
    item.objects = Strings(i.objects());
    item.utility = i.utility();
    item.epoch = i.allocation_epoch() != 0 ? i.allocation_epoch() : m.allocation_epoch();
    set.items.push_back(std::move(item));
  }
  set.unallocatable = Strings(m.unallocatable());
  return set;
}

msg::TaskProgress EncodeProgress(const TaskProgressReport& p) {
  using S = TaskProgressReport::State;
  msg::TaskProgress m;
  m.target_id(p.target);
  m.robot_id(p.robot);
  m.allocation_epoch(p.allocation_epoch);
  switch (p.state) {
    case S::kQueued: m.state(msg::TASK_QUEUED); break;
    case S::kActive: m.state(msg::TASK_ACTIVE); break;
    case S::kRearranging: m.state(msg::TASK_REARRANGING); break;
    case S::kPicked: m.state(msg::TASK_PICKED); break;
    case S::kFailed: m.state(msg::TASK_FAILED); break;
    case S::kReleased: m.state(msg::TASK_RELEASED); break;
  }
  for (const auto& o : p.removed) m.removed_objects().push_back(o);
  m.graph_depth(p.depth);
  m.reason(p.reason.substr(0, 512));
  return m;
}

TaskProgressReport DecodeProgress(const msg::TaskProgress& m) {
  using S = TaskProgressReport::State;
  TaskProgressReport p;
  p.target = m.target_id().to_string();
  p.robot = m.robot_id().to_string();
  p.allocation_epoch = m.allocation_epoch();
  switch (m.state()) {
    case msg::TASK_QUEUED: p.state = S::kQueued; break;
    case msg::TASK_ACTIVE: p.state = S::kActive; break;
    case msg::TASK_REARRANGING: p.state = S::kRearranging; break;
    case msg::TASK_PICKED: p.state = S::kPicked; break;
    case msg::TASK_FAILED: p.state = S::kFailed; break;
    case msg::TASK_RELEASED: p.state = S::kReleased; break;
  }
  p.removed = Strings(m.removed_objects());
  p.depth = m.graph_depth();
  p.reason = m.reason().to_string();
  return p;
}

msg::AssignmentAck EncodeAck(const AssignmentAcknowledgement& a) {
  msg::AssignmentAck m;
  m.robot_id(a.robot);
  m.agent_epoch(a.agent_epoch);
  m.allocation_epoch(a.allocation_epoch);
  return m;
}

AssignmentAcknowledgement DecodeAck(const msg::AssignmentAck& m) {
  return {m.robot_id().to_string(), m.agent_epoch(), m.allocation_epoch()};
}

msg::TargetRequest EncodeTargetRequest(const TargetRequestMessage& r) {
  msg::TargetRequest m;
  m.request_id(r.request_id);
  for (const auto& t : r.targets) m.target_ids().push_back(t);
  return m;
}

TargetRequestMessage DecodeTargetRequest(const msg::TargetRequest& m) {
  return {m.request_id().to_string(), Strings(m.target_ids())};
}

msg::TargetReply EncodeTargetReply(const TargetReplyMessage& r) {
  msg::TargetReply m;
  m.request_id(r.request_id);
  for (const auto& t : r.accepted) m.accepted().push_back(t);
  for (const auto& [id, why] : r.refused) {
    m.refused().push_back(id);
    m.reasons().push_back(why.substr(0, 255));
  }
  return m;
}

TargetReplyMessage DecodeTargetReply(const msg::TargetReply& m) {
  TargetReplyMessage r{m.request_id().to_string(), Strings(m.accepted()), {}};
  for (std::size_t i = 0; i < m.refused().size(); ++i) {
    r.refused.emplace_back(m.refused()[i].to_string(), i < m.reasons().size()
                                                           ? m.reasons()[i].to_string()
                                                           : std::string("no reason given"));
  }
  return r;
}

}  // namespace mrtmp::wire
