#include "mrtmp/wire/assignment.h"

namespace mrtmp::wire {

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
    for (const auto& o : i.objects()) item.objects.push_back(o.to_string());
    item.utility = i.utility();
    item.epoch = i.allocation_epoch() != 0 ? i.allocation_epoch() : m.allocation_epoch();
    set.items.push_back(std::move(item));
  }
  for (const auto& t : m.unallocatable()) set.unallocatable.push_back(t.to_string());
  return set;
}

}  // namespace mrtmp::wire
