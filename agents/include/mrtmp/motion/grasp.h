#pragma once

/// @file
/// Grasps and placements.
/// - Side grasps (paper sec. 3.1 and 4: side grasps only): the hand horizontal,
///   approaching the object's vertical axis at a yaw angle in [-pi/2, pi/2] about the
///   object, 0 being straight from the robot's side. They stay the basis of obstacle
///   selection.
/// - Top grasps, beyond the paper: the hand pointing down onto an upright cylinder or box,
///   the fingers closing across it at a yaw, where there is room for them.
/// - Lying grasps: the same from above onto a cylinder lying on its side (closing across
///   its diameter) or a box resting on another face, so that an object knocked over can
///   still be cleared.
/// Placements set a held object upright in a safe region, whichever way it was grasped.
///
/// TCP frame convention (the default hand's TCP, and any hand described the same way):
/// z is the approach direction (out of the palm), y the fingers' closing axis.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "mrtmp/common/error.h"
#include "mrtmp/common/robot_model.h"
#include "mrtmp/common/scene.h"

namespace mrtmp::motion {

struct GraspOptions {
  double pregrasp_distance = 0.10;  ///< m backed off along the approach before and after
  double lift_height = 0.10;        ///< m lifted after closing
  double clearance = 0.01;          ///< m of opening beyond the object's width
  /// m the hand opens at most (a MotionLayer takes its robot YAML's open width where that
  /// is less)
  double max_opening = std::numeric_limits<double>::infinity();
  double max_tilt = 0.2;            ///< rad an object's axis may lean and still be side-grasped
  /// m from the TCP back to the palm (the hand's geometry other than the fingers) along
  /// the approach; a grasp stops short of the object's centre so that the object keeps
  /// `palm_clearance` from the palm. Infinite: grasps at the centre.
  double palm_distance = std::numeric_limits<double>::infinity();
  double palm_clearance = 0.008;
};

/// The distance from the tool frame back to the palm along the tool's z: the nearest
/// point of the collision geometry of `hand_link` (not of the links below it).
double PalmDistance(const RobotModel& model, const std::string& hand_link,
                    const std::string& tool_link);

/// How a hand takes an object (see the file comment).
enum class GraspFamily { kSide, kTop, kLying };
/// "side", "top", "lying".
const char* GraspFamilyName(GraspFamily family);
/// The family of that name; throws std::invalid_argument for another.
GraspFamily ParseGraspFamily(const std::string& name);

/// Which families a hand tries: the paper's side grasps only, or all of them.
enum class GraspSet { kSide, kAll };
/// "side", "all".
const char* GraspSetName(GraspSet set);

/// The poses of one grasp, TCP in W.
struct SideGrasp {
  GraspFamily family = GraspFamily::kSide;
  /// Side: rad about the object's axis; 0 = straight from the robot's side. Top and
  /// lying: rad of the closing axis about the vertical; 0 = across the line from the
  /// robot's base to the object.
  double angle = 0;
  bool flipped = false;  ///< the hand turned 180 degrees about the approach axis
  Pose X_WG;             ///< TCP at the grasp
  Pose X_WPre;           ///< before (and after) the grasp, backed off along the approach
  Pose X_WLift;          ///< after closing, lifted
  double width = 0;      ///< object width across the fingers
  double opening = 0;    ///< finger gap to approach with
  Pose X_TO;             ///< the object in the TCP frame once grasped
};

using Grasp = SideGrasp;

/// `n` angles evenly spaced in [-pi/2, pi/2] (both ends included; n >= 2).
std::vector<double> GraspAngles(int n);

/// The side grasp of `object` by a robot based at X_WB, or why there is none (object not
/// upright, too wide for the hand).
Expected<SideGrasp, std::string> MakeSideGrasp(const SceneObject& object, const Pose& X_WB,
                                               double angle, bool flipped,
                                               const GraspOptions& options = {});

/// A grasp from above (top or lying, by how the object rests; see the file comment),
/// the closing axis at `angle` about the vertical, or why there is none: the object
/// leans (neither upright nor lying), is too wide across the fingers at that angle, or a
/// lying cylinder would be closed on other than across its diameter. The TCP goes down
/// until the palm keeps `palm_clearance` above the object's top, at most to its middle.
Expected<SideGrasp, std::string> MakeTopGrasp(const SceneObject& object, const Pose& X_WB,
                                              double angle, const GraspOptions& options = {});

/// The closing-axis angles worth trying from above: `n` over the full turn for an upright
/// cylinder; for a box, along each of its horizontal axes (both ways); for a lying
/// cylinder, across its axis (both ways). Empty when the object leans.
std::vector<double> TopGraspAngles(const SceneObject& object, const Pose& X_WB, int n = 8,
                                   const GraspOptions& options = {});

/// The TCP pose that sets a held object (grasped as X_TO) upright on `slot`, the hand
/// horizontal and pointing away from the robot's base, and the pose backed off from it.
struct Placement {
  Pose X_WG;    ///< TCP when the object touches down
  Pose X_WPre;  ///< TCP above it before descending
};
/// `yaw_offset` (rad) turns the approach from pointing straight away from the base.
Placement MakePlacement(const SceneObject& object, const Pose& X_TO, const Eigen::Vector3d& slot,
                        const Pose& X_WB, const GraspOptions& options = {}, double yaw_offset = 0);

}  // namespace mrtmp::motion
