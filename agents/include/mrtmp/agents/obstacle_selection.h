#pragma once

/// @file
/// Obstacle selection (paper sec. 3.1): which objects one robot must re-arrange before it
/// can side-grasp a target, as an approximate count for task allocation.
///
/// 1. The side-grasp angles in [-pi/2, pi/2] about the target's axis are discretised; an
///    angle is feasible when the robot reaches the grasp and its pre-grasp, ignoring every
///    object (IK; the solution must be free of self-collision and of the table and the
///    fixtures). alpha and beta are the largest and the smallest feasible angle.
/// 2. Two rays leave the target's centre towards the robot at alpha and beta (angle 0
///    points at the robot's base). The paper ends them "when there are no more obstacles
///    along their paths"; here that reads: both rays are as long as needed for the
///    triangle they span with the target's centre to hold every object that lies in the
///    wedge between them, on the robot's side and no farther than the robot's base. So
///    the rays end where, beyond them, the wedge holds no more obstacles. With nothing in
///    the wedge they have no length. A triangle cannot hold a wedge of nearly pi (its
///    rays would be collinear), so the rays span at most 120 degrees about the middle of
///    [beta, alpha].
/// 3. The triangle is inflated on all three sides by the radius of the end-effector's
///    bounding sphere; every object whose footprint (not only its centre) meets the
///    inflated triangle is in O(r, t).

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "mrtmp/common/allocation_messages.h"
#include "mrtmp/common/robot_model.h"
#include "mrtmp/common/scene.h"
#include "mrtmp/motion/grasp.h"
#include "mrtmp/motion/ik.h"

namespace mrtmp::agents {

struct ObstacleSelectionOptions {
  int angles = 19;  ///< grasp angles in [-pi/2, pi/2] (the authors used 11)
  /// m; < 0: the bounding sphere of the hand and fingers, about the tool frame.
  double end_effector_radius = -1;
  std::string tool_link;  ///< empty: the robot YAML's tool frame
  motion::GraspOptions grasp;
  motion::IkOptions ik;  ///< IK of grasps and pre-grasps
};

/// What obstacle selection found for one (robot, target).
struct Selection {
  std::string target;
  bool feasible = false;
  std::string reason;                   ///< why infeasible
  std::vector<double> feasible_angles;  ///< rad
  double alpha = 0;                     ///< largest feasible angle
  double beta = 0;                      ///< smallest feasible angle
  /// Target centre and the two ray ends (W, xy), before inflation.
  std::array<Eigen::Vector2d, 3> triangle = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                             Eigen::Vector2d::Zero()};
  double inflation = 0;                ///< m the triangle is grown by
  std::vector<std::string> obstacles;  ///< O(r, t), sorted
};

/// The bid of `robot` (its agent's incarnation `epoch`) in `round` that `s` makes (the
/// allocator's input, paper sec. 3.2).
ObstacleBid BidOf(const Selection& s, std::uint64_t round, const std::string& robot,
                  std::uint64_t epoch);
/// `s` as the agent's report and trace record it.
nlohmann::json SelectionRecord(const Selection& s, std::uint64_t round);

/// One robot's obstacle selection. Thread-compatible: Select is const.
class ObstacleSelector {
 public:
  /// `robot` of `scene` (its base, and its initial joints as the IK seed); the static
  /// world (table, fixtures) comes from `scene`.
  ObstacleSelector(std::shared_ptr<const RobotModel> model, const SceneRobot& robot,
                   const Scene& scene, ObstacleSelectionOptions options = {});
  ~ObstacleSelector();

  /// Selection for `target` among the objects of `scene` (the current world). An
  /// unknown target, and one on another work cell's table than the robot's
  /// (Scene::CellOf), is infeasible with that reason.
  Selection Select(const Scene& scene, const std::string& target) const;

  double end_effector_radius() const { return radius_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double radius_ = 0;
};

/// The objects of `scene` other than `except` whose footprint meets the triangle grown
/// by `inflation`, sorted by id.
std::vector<std::string> ObjectsInInflatedTriangle(const Scene& scene,
                                                   const std::array<Eigen::Vector2d, 3>& tri,
                                                   double inflation, const std::string& except);

}  // namespace mrtmp::agents
