#include "mrtmp/world/target_ownership.h"

#include <fmt/format.h>

namespace mrtmp::world {

void TargetOwnership::OnAllocation(std::uint64_t epoch,
                                   const std::map<std::string, std::string>& picks) {
  if (epoch <= epoch_) return;
  for (const auto& [target, robot] : owner_) former_[target].insert(robot);
  epoch_ = epoch;
  owner_ = picks;
}

Check TargetOwnership::MayGrasp(const std::string& robot, const std::string& object) const {
  auto f = former_.find(object);
  if (f == former_.end() || !f->second.count(robot)) return Ok{};
  auto o = owner_.find(object);
  if (o != owner_.end() && o->second == robot) return Ok{};
  return Fails(fmt::format("target '{}' was reallocated {} (allocation epoch {})", object,
                           o == owner_.end() ? std::string("away") : "to '" + o->second + "'",
                           epoch_));
}

nlohmann::json TargetOwnership::ToJson() const {
  return {{"epoch", epoch_}, {"owner", owner_}, {"former", former_}};
}

void TargetOwnership::FromJson(const nlohmann::json& j) {
  epoch_ = j.at("epoch");
  owner_ = j.at("owner").get<std::map<std::string, std::string>>();
  former_ = j.at("former").get<std::map<std::string, std::set<std::string>>>();
}

}  // namespace mrtmp::world
