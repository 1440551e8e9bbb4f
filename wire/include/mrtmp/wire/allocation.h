#pragma once

/// @file
/// The allocation topics on the wire: rounds (alloc/announce), bids (alloc/bid),
/// allocations (alloc/assignment), their acknowledgements (alloc/ack), progress
/// (task/progress), and requests for more targets (alloc/target_request and _reply). Headers are left to the
/// writers, which stamp them; strings longer than their bound are cut.

#include "mrtmp/common/allocation_messages.h"
#include "mrtmp/msg/allocation.h"

namespace mrtmp::wire {

msg::TargetAnnouncement EncodeAnnouncement(const RoundAnnouncement& round);
RoundAnnouncement DecodeAnnouncement(const msg::TargetAnnouncement& message);

msg::Bid EncodeBid(const ObstacleBid& bid);
ObstacleBid DecodeBid(const msg::Bid& message);

msg::AssignmentSet EncodeAssignment(const AssignmentSet& set);
/// An item without an epoch of its own (0) takes the set's.
AssignmentSet DecodeAssignment(const msg::AssignmentSet& message);

msg::TaskProgress EncodeProgress(const TaskProgressReport& progress);
TaskProgressReport DecodeProgress(const msg::TaskProgress& message);

msg::AssignmentAck EncodeAck(const AssignmentAcknowledgement& ack);
AssignmentAcknowledgement DecodeAck(const msg::AssignmentAck& message);

msg::TargetRequest EncodeTargetRequest(const TargetRequestMessage& request);
TargetRequestMessage DecodeTargetRequest(const msg::TargetRequest& message);

msg::TargetReply EncodeTargetReply(const TargetReplyMessage& reply);
/// A refused target the reply gives no reason for reads "no reason given".
TargetReplyMessage DecodeTargetReply(const msg::TargetReply& message);

}  // namespace mrtmp::wire
