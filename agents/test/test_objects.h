#pragma once

// Objects for the agents' tests.

#include <string>

#include "mrtmp/common/scene.h"

namespace mrtmp::agents::test {

/// A can (0.03 m radius, 0.12 m tall) standing on the example scene's table at (x, y).
inline SceneObject Can(const std::string& id, double x, double y) {
  SceneObject o;
  o.id = id;
  o.shape = Shape::Cylinder(0.03, 0.12);
  o.X_WO = MakePose({x, y, 0.81}, 0, 0, 0);
  o.mass = 0.2;
  return o;
}

}  // namespace mrtmp::agents::test
