#pragma once

// The Panda of deploy/robots for the motion tests.

#include <cmath>
#include <memory>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/robot_model.h"

namespace mrtmp::motion::test {

inline std::shared_ptr<const RobotModel> PandaModel() {
  static const auto model = std::make_shared<const RobotModel>(
      LoadRobotDescription(ResolveDataUri("mrtmp://robots/panda.urdf", {}).string()));
  return model;
}

inline Eigen::VectorXd Ready(double finger = 0.04) {
  Eigen::VectorXd q(8);
  q << 0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4, finger;
  return q;
}

}  // namespace mrtmp::motion::test
