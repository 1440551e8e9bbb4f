#pragma once

/// @file
/// Allocations on the wire (topic alloc/assignment, msg::AssignmentSet): the allocator
/// writes them, the agents read them.

#include "mrtmp/common/assignment.h"
#include "mrtmp/msg/allocation.h"

namespace mrtmp::wire {

/// The header is left to the writer, which stamps it.
msg::AssignmentSet EncodeAssignment(const AssignmentSet& set);
/// An item without an epoch of its own (0) takes the set's.
AssignmentSet DecodeAssignment(const msg::AssignmentSet& message);

}  // namespace mrtmp::wire
