#pragma once

/// @file
/// An allocation as the allocator publishes it and the agents read it (paper sec. 3.2):
/// every robot's tasks in queue order. The wire library converts it to and from its
/// message (mrtmp/wire/assignment.h).

#include <cstdint>
#include <string>
#include <vector>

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

}  // namespace mrtmp
