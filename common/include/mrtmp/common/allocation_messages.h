#pragma once

/// @file
/// What the allocator and the agents tell each other (paper sec. 3.2): the rounds, the
/// agents' bids (obstacle selection, sec. 3.1), the allocation and its acknowledgements,
/// and each target's progress; and the requests for more targets during a run. The wire library converts each to and from its message
/// (mrtmp/wire/allocation.h).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace mrtmp {

/// One task of one robot.
struct AssignmentItem {
  enum class Kind {
    kPick,   ///< pick the target; `objects` are those the utility counted
    kClear,  ///< clear `objects` for another robot's pick of the target
  };
  std::string target;
  std::string robot;
  std::uint32_t order = 0;  ///< queue position among the robot's items
  Kind kind = Kind::kPick;
  std::vector<std::string> objects;
  double utility = 0;
  /// The allocation this item comes from (merged work cells keep an older one's items).
  std::uint64_t epoch = 0;

  bool operator==(const AssignmentItem&) const = default;
};

struct AssignmentSet {
  std::uint64_t round = 0;
  std::uint64_t epoch = 0;
  std::string mode;  ///< "greedy", "optimal" or "makespan"
  std::vector<AssignmentItem> items;
  std::vector<std::string> unallocatable;

  bool operator==(const AssignmentSet&) const = default;
};

/// A round: the targets the invited agents bid for.
struct RoundAnnouncement {
  std::uint64_t round = 0;
  std::vector<std::string> targets;
  std::vector<std::string> robots;  ///< the agents invited to bid
  double bid_timeout = 0;           ///< s the allocator waits for bids
  std::string cell;                 ///< the work cell whose round it is ("" for one table)

  bool operator==(const RoundAnnouncement&) const = default;
};

/// One agent's bid for one target: its obstacle selection O(r, t) (sec. 3.1).
struct ObstacleBid {
  std::uint64_t round = 0;
  std::string robot;
  std::uint64_t agent_epoch = 0;
  std::string target;
  bool feasible = false;  ///< some side-grasp angle is reachable
  double alpha = 0;       ///< largest feasible grasp angle (rad)
  double beta = 0;        ///< smallest feasible grasp angle (rad)
  std::vector<std::string> obstacles;
  /// The selection triangle on the table plane (W): target centre, alpha end, beta end.
  std::vector<Eigen::Vector2d> triangle;
  double inflation = 0;  ///< m the triangle is grown by
  std::string reason;    ///< why infeasible (at most 256 characters on the wire)

  bool operator==(const ObstacleBid&) const = default;
};

/// Where one target's task stands, as its robot reports it.
struct TaskProgressReport {
  enum class State { kQueued, kActive, kRearranging, kPicked, kFailed, kReleased };
  std::string target;
  std::string robot;
  std::uint64_t allocation_epoch = 0;
  State state = State::kActive;
  std::vector<std::string> removed;  ///< objects re-arranged for it so far
  std::uint32_t depth = 0;           ///< depth of the AND/OR graph network
  std::string reason;                ///< why it failed (at most 512 characters on the wire)

  bool operator==(const TaskProgressReport&) const = default;
};

/// An agent's acknowledgement that it holds an allocation (topic alloc/ack).
struct AssignmentAcknowledgement {
  std::string robot;
  std::uint64_t agent_epoch = 0;
  std::uint64_t allocation_epoch = 0;

  bool operator==(const AssignmentAcknowledgement&) const = default;
};

/// Targets to add to a running run (topic alloc/target_request, `mrtmp add-targets`).
struct TargetRequestMessage {
  std::string request_id;  ///< echoed in the reply
  std::vector<std::string> targets;

  bool operator==(const TargetRequestMessage&) const = default;
};

/// The allocator's answer to one TargetRequestMessage (alloc/target_reply).
struct TargetReplyMessage {
  std::string request_id;
  std::vector<std::string> accepted;  ///< targets from now on
  /// The others, each with why (at most 255 characters on the wire).
  std::vector<std::pair<std::string, std::string>> refused;

  bool operator==(const TargetReplyMessage&) const = default;
};

}  // namespace mrtmp
