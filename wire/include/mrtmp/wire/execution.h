#pragma once

/// @file
/// Arm commands on the wire (topic exec/command, msg::TrajectoryCommand): the agent
/// encodes, the world decodes, both here.

#include "mrtmp/common/arm_command.h"
#include "mrtmp/msg/execution.h"

namespace mrtmp::wire {

msg::TrajectoryCommand EncodeCommand(const ArmCommand& command);

/// Every field as sent; sizes are not checked here (the world's validation names what is
/// wrong with a command).
ArmCommand DecodeCommand(const msg::TrajectoryCommand& message);

}  // namespace mrtmp::wire
