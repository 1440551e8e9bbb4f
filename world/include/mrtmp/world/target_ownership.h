#pragma once

/// @file
/// The world's guard against double picks: an agent cut off from the allocator (a
/// partition, a process stopped for a while) may still hold a target that was meanwhile
/// reallocated. Every grasp goes through the world, so the world refuses a robot's grasp
/// of a target the newest allocation it knows took away from that robot. A robot may
/// still grasp a target it was never allocated (another robot's target in its way, moved
/// as a blocker): that is no pick.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "mrtmp/common/error.h"

namespace mrtmp::world {

/// Not thread-safe: the caller serialises.
class TargetOwnership {
 public:
  /// The pick assignments (target -> robot) of an allocation epoch. An epoch older than
  /// or equal to the newest seen is ignored; a newer one replaces it.
  void OnAllocation(std::uint64_t epoch, const std::map<std::string, std::string>& picks);

  /// Passes unless `robot` may not grasp `object` now: it was allocated the target in an
  /// earlier epoch and the newest gives it to another robot or to none (then says so).
  Check MayGrasp(const std::string& robot, const std::string& object) const;

  std::uint64_t epoch() const { return epoch_; }

  /// For the world's journal, and back (a restarted world keeps refusing what its
  /// predecessor refused). FromJson throws nlohmann::json::exception when malformed.
  nlohmann::json ToJson() const;
  void FromJson(const nlohmann::json& json);

 private:
  std::uint64_t epoch_ = 0;
  std::map<std::string, std::string> owner_;             // newest epoch
  std::map<std::string, std::set<std::string>> former_;  // robots it was allocated to before
};

}  // namespace mrtmp::world
