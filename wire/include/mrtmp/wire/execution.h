#pragma once

/// @file
/// Arm commands and their outcomes on the wire: the command (topic exec/command,
/// msg::TrajectoryCommand) the agent encodes and the world decodes; its result
/// (exec/result, msg::ExecutionResult) and the forbidden contacts (world/contact,
/// msg::CollisionEvent) the world encodes and the agents decode, all here.

#include "mrtmp/common/arm_command.h"
#include "mrtmp/msg/execution.h"

namespace mrtmp::wire {

msg::TrajectoryCommand EncodeCommand(const ArmCommand& command);

/// Every field as sent; sizes are not checked here (the world's validation names what is
/// wrong with a command).
ArmCommand DecodeCommand(const msg::TrajectoryCommand& message);

/// The message's bounds hold: the reason is cut at 512 characters, the contacts at 1024
/// (the first ones, in the order of their episodes).
msg::ExecutionResult EncodeResult(const ExecResult& result);
/// Every field as sent; an unknown status reads as kAborted (the motion did not finish).
ExecResult DecodeResult(const msg::ExecutionResult& message);

msg::CollisionEvent EncodeCollision(const ContactEvent& contact);
ContactEvent DecodeCollision(const msg::CollisionEvent& message);

}  // namespace mrtmp::wire
