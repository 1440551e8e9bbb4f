#pragma once

/// @file
/// The scene model: a table, movable objects, static fixtures, robots and safe
/// regions, as the paper's table-top setup needs (paper sec. 2.3, Fig. 1).
/// Formats: the documented mrtmp scene YAML and MoveIt PlanningScene YAML, detected
/// automatically (see docs/scenes.md).

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mrtmp/common/error.h"
#include "mrtmp/common/geometry.h"

namespace mrtmp {

/// A primitive centred on its frame; a cylinder's axis is the frame's z axis.
struct Shape {
  enum class Kind { kBox, kCylinder };
  Kind kind = Kind::kBox;
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  ///< full side lengths (box)
  double radius = 0;                                   ///< cylinder
  double length = 0;                                   ///< cylinder, along z

  static Shape Box(double x, double y, double z);
  static Shape Cylinder(double radius, double length);
};

/// Name of a shape kind as written in scene files ("box", "cylinder").
const char* ShapeKindName(Shape::Kind kind);

/// Where an object is (the status every world-state message carries).
enum class ObjectStatus { kOnTable, kHeld, kInSafeRegion, kFallen };

/// "on_table", "held", "in_safe_region", "fallen".
const char* ObjectStatusName(ObjectStatus status);

/// Where an element came from in its source file, for error messages
/// (e.g. "objects[3]" or "world.collision_objects[5]").
struct Origin {
  std::string field;
};

/// A movable object; X_WO is the pose of its centre.
struct SceneObject {
  std::string id;
  Shape shape;
  Pose X_WO = Pose::Identity();
  double mass = 0.2;  ///< kg
  Origin origin;
};

/// A static obstacle that is never moved.
struct Fixture {
  std::string id;
  Shape shape;
  Pose X_WF = Pose::Identity();
  Origin origin;
};

/// A table. Frame T sits at the centre of the top surface, z up. A scene with several
/// tables has several work cells: each robot works at the table nearest its base
/// (Scene::CellOf), and the tables' tops share one height (the world's support plane).
struct Table {
  std::string id = "table";  ///< a cell's name; the body name in contacts and collisions
  Pose X_WT = Pose::Identity();
  double size_x = 0.9;
  double size_y = 1.0;
  double thickness = 0.05;
  Origin origin;
};

/// A robot of the scene and the robot description (URDF) it is built from.
struct SceneRobot {
  std::string id;
  std::string description;  ///< as written: mrtmp://..., a path, relative to the scene
  std::filesystem::path description_path;  ///< resolved path (empty until resolved)
  Pose X_WB = Pose::Identity();            ///< base pose
  std::vector<double> initial_joints;      ///< actuated joints in URDF chain order
  Origin origin;
};

/// A rectangle where removed objects are placed. Frame S sits at the centre of its surface.
struct SafeRegion {
  std::string id;
  Pose X_WS = Pose::Identity();
  double size_x = 0.3;
  double size_y = 0.3;
  Origin origin;
};

/// The robot a generated or imported scene uses unless told otherwise.
inline constexpr char kDefaultRobotDescription[] = "mrtmp://robots/panda.urdf";

/// Default distance (m) between the slots of a safe region, where removed objects go:
/// far enough apart that the default robot's wrist, low beside a side-grasped object, passes the
/// neighbouring objects while setting one down.
inline constexpr double kDefaultSafeSlotSpacing = 0.12;

/// The slot centres of a safe region, on its surface: a grid `spacing` apart, row by row
/// (at least one slot). The world and the agents use the same slots.
std::vector<Eigen::Vector3d> SafeSlots(const SafeRegion& region,
                                       double spacing = kDefaultSafeSlotSpacing);

/// The index (into SafeSlots) of the slot whose grid cell holds the point p_W (its
/// horizontal position), or -1 when p_W is outside every cell.
int SafeSlotAt(const SafeRegion& region, const Eigen::Vector3d& p_W,
               double spacing = kDefaultSafeSlotSpacing);

/// The id of slot `index` of a region: "<region id>/<index>".
std::string SafeSlotId(const SafeRegion& region, std::size_t index);

/// A whole scene.
struct Scene {
  std::string name;
  std::string source;                     ///< file it came from, or "generated"
  std::vector<Table> tables = {Table{}};  ///< one per work cell, at least one
  std::vector<SceneObject> objects;
  std::vector<Fixture> fixtures;
  std::vector<SceneRobot> robots;
  std::vector<SafeRegion> safe_regions;
  std::vector<std::string> targets;

  const SceneObject* FindObject(const std::string& id) const;
  const SceneRobot* FindRobot(const std::string& id) const;
  /// The table whose top holds the point p_W (its horizontal position), or nullptr.
  const Table* TableUnder(const Eigen::Vector2d& p_W) const;
  /// The table nearest the point p_W (horizontally, to its outline): a robot's work cell.
  const Table& NearestTable(const Eigen::Vector2d& p_W) const;
  /// The work cell (table id) of a robot: the table nearest its base.
  const std::string& CellOf(const SceneRobot& robot) const;
  /// The height of the tables' tops (the first table's; validation checks they agree).
  double TableTop() const;
};

/// The format of a scene file.
enum class SceneFormat { kMrtmp, kMoveIt };

/// How a scene file is read.
struct SceneLoadOptions {
  /// MoveIt scenes are collision worlds, not physical ones: objects within this
  /// distance (m) above or below the table top are placed onto it, with a warning.
  /// Negative: nothing is moved and every primitive but the table becomes a fixture
  /// (the exact collision world, e.g. for motion-planning benchmarks).
  double moveit_support_tolerance = 0.05;
  /// Robot description used for robots of MoveIt scenes.
  std::string moveit_robot_description = kDefaultRobotDescription;
  /// Joints (URDF chain order) a MoveIt scene's robot starts in when the scene leaves
  /// them unset (no joint_state, or every value 0: MoveIt's default, which can put an arm
  /// in self-collision); empty: the ready pose of its robot YAML (RobotConfig::ready).
  std::vector<double> moveit_unset_joints;
  /// Keep a MoveIt scene's unset joints as they are (clamped into the limits).
  bool moveit_keep_unset_joints = false;
};

/// Parses scene YAML text. `source` names it in errors. Relative robot descriptions
/// resolve against `base_dir`. Throws ConfigError naming field and value.
Scene ParseScene(const std::string& yaml_text, const std::string& source,
                 const std::filesystem::path& base_dir, const SceneLoadOptions& options = {},
                 std::vector<std::string>* warnings = nullptr);

/// Reads, parses and validates a scene file (either format). Throws SceneError with
/// every problem found.
Scene LoadScene(const std::filesystem::path& path, const SceneLoadOptions& options = {},
                std::vector<std::string>* warnings = nullptr);

/// Detects the format of parsed YAML text: kMoveIt when it has world.collision_objects.
SceneFormat DetectSceneFormat(const std::string& yaml_text, const std::string& source);

/// The allowed_collision_matrix of a MoveIt PlanningScene (YAML text): the pairs whose
/// contact is allowed. Empty when the scene has none. Throws ConfigError naming `source`.
std::vector<std::pair<std::string, std::string>> MoveItAllowedCollisions(
    const std::string& yaml_text, const std::string& source);

/// Writes a scene as mrtmp scene YAML (round-trips through ParseScene).
std::string SceneToYaml(const Scene& scene);

/// A stable hex digest of the scene's content (not of its formatting).
std::string SceneDigest(const Scene& scene);
/// The digest of what does not move in the scene: all of it but the objects' poses. Once
/// objects have moved, a scene rebuilt from the world's states has this one still.
std::string FixedSceneDigest(const Scene& scene);

/// Every problem of a scene, each naming the field and value.
class SceneError : public ConfigError {
 public:
  explicit SceneError(std::vector<ConfigError> problems);
  const std::vector<ConfigError>& problems() const { return problems_; }

 private:
  std::vector<ConfigError> problems_;
};

/// Tolerances of scene validation.
struct ValidationOptions {
  double overlap_tolerance = 1e-3;  ///< m two objects may interpenetrate (contact is fine)
  double support_tolerance = 2e-3;  ///< m between an object's bottom and its support
};

/// Checks a scene: duplicate ids, unknown targets, NaN/inf, non-positive sizes, no
/// table, tables that overlap or whose tops differ in height, overlapping objects,
/// objects off every table or floating, missing or unreadable
/// robot descriptions, initial joints outside their limits. Returns every problem.
std::vector<ConfigError> ValidateScene(const Scene& scene, const ValidationOptions& options = {});

/// Extra checks before a run: at least one robot, one target and one safe region.
std::vector<ConfigError> ValidateSceneForRun(const Scene& scene);

/// Replaces the scene's targets by `ids` (each must be an object) and throws ConfigError
/// naming `source` otherwise.
void SetTargets(Scene& scene, const std::vector<std::string>& ids, const std::string& source);

/// The lowest z of a shape placed at X_WO.
double LowestPoint(const Shape& shape, const Pose& X_WO);

/// The highest z of a shape placed at X_WO.
double HighestPoint(const Shape& shape, const Pose& X_WO);

/// The convex outline of a shape projected onto the xy plane of W.
Polygon2 Footprint(const Shape& shape, const Pose& X_WO);

/// True when two shapes' vertical extents and footprints overlap by more than `tolerance`
/// (the scene check's test; a box tilted about a horizontal axis counts by its hull).
bool ShapesOverlap(const Shape& a, const Pose& X_WA, const Shape& b, const Pose& X_WB,
                   double tolerance);

/// The table top as a polygon in W's xy plane.
Polygon2 TableFootprint(const Table& table);

}  // namespace mrtmp
