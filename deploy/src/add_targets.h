#pragma once

// `mrtmp add-targets`: asks the allocator of a running run to pick more targets.

#include <string>
#include <vector>

#include "mrtmp/common/process.h"

namespace mrtmp::deploy {

class AddTargets : public Role {
 public:
  /// `wait`: seconds to wait for the allocator to answer.
  AddTargets(const CommonOptions& common, std::vector<std::string> targets, double wait);
  /// Exit 0 when every target was accepted, 1 when some were refused or no allocator
  /// answered in time.
  int Run(StopSignal& stop) override;

 private:
  CommonOptions common_;
  std::vector<std::string> targets_;
  double wait_;
};

}  // namespace mrtmp::deploy
