#pragma once

/// @file
/// The table as the world reports it, on the wire: each object (topic world/object,
/// msg::ObjectState), each arm (robot/state, msg::RobotState) and the world's clock
/// (world/status, msg::WorldStatus). The world encodes, the agents decode, both here.

#include <string>

#include "mrtmp/common/error.h"
#include "mrtmp/common/world_messages.h"
#include "mrtmp/msg/world.h"

namespace mrtmp::wire {

msg::ObjectState EncodeObject(const ObjectRecord& object);
/// The record as sent, its object's origin left empty. The message must pass CheckObject.
ObjectRecord DecodeObject(const msg::ObjectState& message);
/// Passes when DecodeObject may read `message`: an object id, a shape and a pose that
/// convert; else says why not.
Check CheckObject(const msg::ObjectState& message);

/// An unknown status on the wire reads as kFallen: off the table, nobody's to pick.
msg::ObjectStatus EncodeStatus(ObjectStatus status);
ObjectStatus DecodeStatus(msg::ObjectStatus status);

msg::RobotState EncodeArm(const ArmReport& arm);
/// Every field as sent; an unknown activity reads as kStopped.
ArmReport DecodeArm(const msg::RobotState& message);

msg::WorldStatus EncodeClock(const WorldClock& clock);
WorldClock DecodeClock(const msg::WorldStatus& message);

}  // namespace mrtmp::wire
