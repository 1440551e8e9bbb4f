#pragma once

/// @file
/// A seeded generator of the paper's clutter scenes (paper sec. 4): two arms facing each
/// other across a table, targets among N objects; more robots around a larger table; or
/// K work cells, each such a table with its two arms. The same options give the same
/// scene on any machine (own random-number mapping, no libm-dependent sampling order).

#include <cstdint>
#include <string>
#include <vector>

#include "mrtmp/common/scene.h"

namespace mrtmp {

/// Options of the clutter generator.
struct ClutterOptions {
  int objects = 16;        ///< N objects, targets included
  std::uint64_t seed = 1;  ///< same seed, same scene
  int robots = 2;          ///< 2: facing across the table; more: spread around a larger table
  /// K > 0: K work cells in a row along y, kCellPitch apart, each a two-robot table
  /// ("cell1", ...; robots r1, r2 in cell 1, r3, r4 in cell 2, ...) with `objects`
  /// objects and `num_targets` targets of its own, cell k drawn with seed `seed + k - 1`;
  /// `robots` is ignored. 0: one table.
  int cells = 0;
  int num_targets = 2;  ///< targets drawn among the objects within reach
  /// Degree of clutter in [0, 1]: the share of the placement area the objects' footprints
  /// cover grows linearly from 10 % (0) to 40 % (1).
  double clutter = 0.5;
  double box_fraction = 0.25;  ///< share of boxes; the rest are cylinders
  double min_gap = 0.01;       ///< m between any two objects
  /// The robots' descriptions (URDF paths or mrtmp:// URIs), cycled over the robots: r1
  /// takes the first, r2 the second, and so on (work cells: over each cell's two).
  std::vector<std::string> robot_descriptions = {kDefaultRobotDescription};
  /// Initial joints of every robot (URDF chain order); empty: each robot's ready pose
  /// (RobotConfig::ready of its robot YAML).
  std::vector<double> initial_joints;
  /// Horizontal distances from a robot's base within which a point counts as in reach.
  double reach_min = 0.30;
  double reach_max = 0.75;
};

/// m between the centres of neighbouring work cells: far enough that no arm, holding an
/// object, can touch another cell's arms, table, objects or safe regions by the bound of
/// RobotModel::Reach (1.16 m from the default robot's shoulder), so the world simulates each cell
/// on its own.
inline constexpr double kCellPitch = 3.0;

/// The description URI of a robot model named on a command line: a name without a path
/// ("x") is the one in the data directory's robots/ (mrtmp://robots/x.urdf); a path or URI
/// stays as it is.
std::string RobotModelUri(const std::string& name);

/// Generates a scene. Throws ConfigError (source "generator") for impossible options,
/// e.g. more objects than fit on the table at the requested clutter.
Scene GenerateClutterScene(const ClutterOptions& options);

/// Safe regions for a scene that has none (a MoveIt scene, say): for each robot one
/// region like the generator's (0.36 x 0.48 m, 12 slots), beside its right shoulder or,
/// when that place is taken, its left, at the table top's height (the world's support
/// plane). A place is taken when the region would overlap the table, a fixture, an
/// object, another safe region or a disc of 0.2 m round another robot's base. Returns one
/// line per region placed, and per robot for which no place was free.
std::vector<std::string> AddDefaultSafeRegions(Scene& scene);

/// True when the point (W, xy) is within reach of the robot by the generator's rule.
bool WithinGeneratorReach(const SceneRobot& robot, const Eigen::Vector2d& p_W,
                          const ClutterOptions& options);

/// A deterministic 64-bit generator with a fixed mapping to doubles, so that results do
/// not depend on the standard library's distributions.
class SeededRandom {
 public:
  explicit SeededRandom(std::uint64_t seed);
  std::uint64_t NextU64();
  /// Uniform in [0, 1).
  double Uniform();
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi);
  /// Uniform integer in [0, n).
  std::uint64_t Index(std::uint64_t n);
  /// Shuffles in place (Fisher-Yates), the same way everywhere.
  template <class T>
  void Shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[Index(i)]);
  }

 private:
  std::uint64_t state_;
};

}  // namespace mrtmp
