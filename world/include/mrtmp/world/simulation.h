#pragma once

/// @file
/// The world's simulation (the paper's CoppeliaSim, sec. 4): a Simbody multibody system
/// of the table, the objects and the arms, which executes the agents' trajectory commands
/// and reports every contact an arm makes. It is the only writer of the WorldState it is
/// given. Nothing here knows about DDS.
///
/// - Objects are free bodies under gravity with compliant contact and friction. Simbody
///   3.7 only detects sphere-sphere and brick-half-space pairs (box-box, box-sphere and
///   cylinder pairs are silently ignored), so each object touches the table through a
///   brick and everything else through spheres inside its exact shape.
/// - Arms are chains of Simbody mobilizers built from the URDF (RobotModel) whose joints
///   follow the commanded trajectories (prescribed motion); their links carry spheres
///   along their collision capsules and inside their boxes, so an arm that sweeps into an
///   object pushes it.
/// - Objects at rest with nothing moving near them sleep: they leave the multibody system
///   (their pose is frozen exactly) and wake when an arm or a moving object comes within
///   `wake_margin`. That is what makes 64 objects simulate faster than real time.
/// - The contact monitor is the judge: after every poll it tests the exact collision
///   geometry (URDF elements, object boxes and cylinders, table, fixtures) with FCL, so
///   no contact goes unreported even where the physics approximates shapes.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mrtmp/common/arm_command.h"
#include "mrtmp/common/error.h"
#include "mrtmp/world/world_state.h"

namespace mrtmp::world {

struct SimulationOptions {
  /// Contact: Simbody's ContactMaterial(stiffness, dissipation, static, dynamic, viscous
  /// friction) and the friction transition velocity (see docs/world.md for
  /// what was measured). `stiffness` is the Hertz modulus (Pa) of the spheres through which
  /// objects and arms touch; `table_stiffness` (N/m per corner) holds objects on the table:
  /// a 0.2 kg object sinks 0.1 mm at 1e4, and the integrator steps 3x less often than at 1e5.
  double stiffness = 1e5;
  double table_stiffness = 1e4;
  double dissipation = 0.9;
  double static_friction = 0.8;
  double dynamic_friction = 0.7;
  double viscous_friction = 0.5;
  double transition_velocity = 0.1;  ///< m/s
  /// Integrator accuracy (Runge-Kutta-Merson). At 1e-3 resting bricks jitter and creep
  /// (measured: 0.5 mm and 0.12 rad in 10 s); at 1e-4 they stay within 10 um over 60 s.
  double accuracy = 1e-4;

  double max_poll_interval = 0.01;  ///< s between two contact and state checks
  /// m: the most any point of a moving arm travels between two contact checks.
  double max_poll_travel = 0.005;

  bool sleeping = true;               ///< false: every object stays in the dynamics
  double sleep_speed = 0.003;         ///< m/s below which an object counts as at rest
  double sleep_angular_speed = 0.05;  ///< rad/s
  double sleep_after = 0.2;           ///< s at rest before an object sleeps
  double wake_margin = 0.02;          ///< m of clearance that wakes a sleeping object

  double start_tolerance = 2e-3;     ///< rad or m: first waypoint vs the arm's joints
  double limit_tolerance = 1e-6;     ///< rad or m beyond a joint limit still accepted
  double velocity_tolerance = 0.01;  ///< share beyond a velocity limit still accepted
  bool stop_on_collision = false;    ///< abort a command at its arm's first collision
  /// m of penetration of a held object into the table that counts as a collision (setting
  /// an object down touches the table).
  double held_table_depth = 0.005;
  double slot_spacing = kDefaultSafeSlotSpacing;  ///< m between safe-region slots
  /// A change of an object's pose below these is not a change of the world (m, rad).
  double pose_tolerance = 1e-3;
  double angle_tolerance = 0.01;
  /// true: one Simbody system per group of work cells that no arm of another group can
  /// reach (see Simulation::Shards); false: one system for every table.
  bool shard_cells = true;
  /// s of simulated time to start at (a world restarted from its journal goes on from the
  /// recorded time).
  double start_time = 0;
};

// The command and result types live in common (arm_command.h): the agents make commands
// and read results, mrtmp::wire carries both.
using mrtmp::ArmCommand;
using mrtmp::GripperStep;
using mrtmp::JointWaypoint;
using mrtmp::ContactEvent;
using mrtmp::ExecResult;
using mrtmp::ExecStatus;
using mrtmp::ExecStatusName;

/// What one call of AdvanceTo changed.
struct SimEvents {
  std::vector<ExecResult> results;
  std::vector<ContactEvent> contacts;
  std::vector<std::size_t> changed_objects;  ///< indices into WorldState::objects()
  std::vector<std::size_t> changed_robots;   ///< indices into WorldState::robots()
  void Clear();
};

struct SimStats {
  long integration_steps = 0;
  long realizations = 0;  ///< states Simbody realized (the unit of its cost)
  long polls = 0;
  long rebuilds = 0;
  int awake_objects = 0;
  double physics_seconds = 0;  ///< wall time spent integrating
  double rebuild_seconds = 0;  ///< wall time spent building Simbody systems
};

/// Not thread-safe: one thread submits commands and advances time.
class Simulation {
 public:
  /// Builds the system from `state`'s scene, robots and objects as they stand (an object a
  /// robot record holds is held from the start); `state` must outlive it. Throws
  /// ConfigError for a scene the physics cannot represent (a safe region whose surface is
  /// not at the table's height).
  Simulation(WorldState& state, const SimulationOptions& options = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Validates a command and, when valid, starts it at the current time. A rejected
  /// command comes back at once with the reason, and nothing moves. A command made
  /// against an earlier world (its `world_version` below the multiple of 2^32 at which
  /// this world's versions start, WorldState::Restore) is rejected: its agent may have
  /// given it up on seeing the restart.
  std::optional<ExecResult> Submit(const ArmCommand& command);
  /// Passes a command that would be accepted now, else gives the reason it would not.
  Check Validate(const ArmCommand& command) const;

  /// Advances simulated time to t, appending what happened to `events`.
  void AdvanceTo(double t, SimEvents& events);
  /// Aborts every command (the world is stopping); their results go to `events`.
  void AbortAll(const std::string& reason, SimEvents& events);
  /// Aborts the robot's running command, if any (its agent is gone): the arm stays where
  /// it is and keeps what it holds. The result goes to `events`. Returns whether one ran.
  bool Abort(const std::string& robot_id, const std::string& reason, SimEvents& events);

  double time() const;
  /// True while an arm executes or an object moves: idle time needs no simulation.
  bool Active() const;
  const SimulationOptions& options() const;
  SimStats stats() const;
  /// Names of the arm's joints that commands drive (its non-gripper joints).
  std::vector<std::string> ArmJointNames(const std::string& robot_id) const;
  /// Safe-region slots and the object in each ("" when free).
  struct Slot {
    std::string region_id;
    std::string slot_id;
    Eigen::Vector3d p_W;
    std::string object_id;
  };
  std::vector<Slot> Slots() const;
  /// The work cells (table ids) simulated together, one list per Simbody system. Cells go
  /// apart when no arm of one, holding the largest object of the scene, can touch an arm,
  /// the table, a safe region or an object of the other (RobotModel::Reach): nothing of
  /// one can then act on the other, and each system integrates and checks contacts at its
  /// own pace. The world's state and its versions stay one.
  std::vector<std::vector<std::string>> Shards() const;
  /// The work cells simulated with object i, or with robot i (an entry of Shards()).
  const std::vector<std::string>& CellsOfObject(std::size_t i) const;
  const std::vector<std::string>& CellsOfRobot(std::size_t i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What the agents of one work cell read, when the world writes each object's and arm's
/// state in the scopes of the cells simulated with it (Simulation::CellsOfObject); the
/// world's SceneInfo says it per table (TableInfo).
struct CellRead {
  std::string cell;                         ///< the table's id
  std::size_t objects = 0;                  ///< objects whose states reach the cell's agents
  std::string digest;                       ///< SceneDigest of the statics with those objects
  std::string fixed_digest;                 ///< FixedSceneDigest of the same
  std::vector<std::string> simulated_with;  ///< the other cells of its Simbody system
};
/// One per table of the scene of `state` (its initial poses, in the scene's order of
/// objects). `scoped` false, every state written in one partition (DDS-Security): every
/// cell reads every object, and its digest is the scene's.
std::vector<CellRead> CellReads(const WorldState& state, const Simulation& simulation, bool scoped);

}  // namespace mrtmp::world
