#pragma once

// mrtmp-bench-mbm's bridge to VAMP (KavrakiLab/vamp), built only when CMake is given a
// VAMP checkout (MRTMP_VAMP_DIR, with MRTMP_NIGH_DIR and MRTMP_PDQSORT_DIR): VAMP's own
// Panda, RRT-Connect and simplification on the same problem, for the ratio in one run.
//
// VAMP is compiled for this CPU's instruction set and Eigen changes its layouts with it,
// so the bridge is a shared library of its own with hidden symbols, and its interface
// carries plain arrays only.

#include <array>
#include <vector>

namespace mrtmp::bench {

/// A box (size = full sides) or a cylinder (radius, length along its z) in the robot's base
/// frame: centre, rotation as a quaternion (x, y, z, w).
struct VampObstacle {
  bool box = true;
  std::array<float, 3> centre{}, size{};
  std::array<float, 4> quaternion_xyzw{0, 0, 0, 1};
  float radius = 0, length = 0;
};

using VampConfiguration = std::array<double, 7>;

struct VampResult {
  bool start_valid = false, goal_valid = false, solved = false;
  double planning_us = 0, simplify_us = 0;
  std::vector<VampConfiguration> path;  ///< the 7 arm joints per state (solved)
};

}  // namespace mrtmp::bench

extern "C" {
/// Whether this build has VAMP (the bridge library is linked).
bool mrtmp_have_vamp();
/// Plans start -> goal among the obstacles.
void mrtmp_vamp_solve(const std::vector<mrtmp::bench::VampObstacle>* obstacles,
                      const mrtmp::bench::VampConfiguration* start,
                      const mrtmp::bench::VampConfiguration* goal, mrtmp::bench::VampResult* out);
}
