#pragma once

// One Simbody system of the world (Simulation runs one per shard): the arms, objects and
// tables of a shard, writing the records of its own WorldState. Its parts live in files of
// their own: the loop and the physics (cell_simulation.cpp), commands (cell_commands.cpp),
// the gripper and grasps (cell_gripper.cpp), sleeping and waking (cell_sleeping.cpp) and
// contact episodes (cell_contacts.cpp).

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mrtmp/common/joint_spline.h"
#include "mrtmp/common/robot_model.h"
#include "mrtmp/world/simulation.h"

#include "command_check.h"
#include "contact_monitor.h"
#include "physics.h"

namespace mrtmp::world::internal {

// Every joint of an arm as the shared quintic spline through its knots (common's
// joint_spline.h, the interpolation the agents timed and checked): C2, so Simbody's
// prescribed motion has continuous accelerations. Before the first knot and after the
// last the joint rests.
class ArmProfile final : public internal::ArmDrive {
 public:
  explicit ArmProfile(const std::vector<double>& q0) : joints_(q0.size()) {
    for (std::size_t j = 0; j < q0.size(); ++j) joints_[j] = JointSpline({{0.0, q0[j], 0.0, 0.0}});
  }

  double Joint(int index, double t, int derivative) const override {
    return joints_[index].Evaluate(t, derivative);
  }

  void Set(int j, std::vector<SplineKnot> knots) { joints_[j] = JointSpline(std::move(knots)); }
  /// Holds joint j where it is at time t from then on.
  void Hold(int j, double t) { joints_[j] = JointSpline({{t, Joint(j, t, 0), 0.0, 0.0}}); }
  double EndTime(int j) const { return joints_[j].knots().back().t; }

 private:
  std::vector<JointSpline> joints_;
};

/// The answer to a command that does not run: rejected, for `reason` (the world version is
/// the caller's to stamp).
ExecResult Rejection(const ArmCommand& command, std::string reason);

class CellSimulation {
 public:
  CellSimulation(WorldState& s, const SimulationOptions& options);

  Check Validate(const ArmCommand& c) const;
  std::optional<ExecResult> Submit(const ArmCommand& command);
  void AdvanceTo(double t_target, SimEvents& events);
  bool Active() const;
  void AbortAll(const std::string& reason, SimEvents& events);
  bool AbortRobot(const std::string& robot_id, const std::string& reason, SimEvents& events);
  SimStats Stats() const;
  std::vector<std::string> ArmJointNames(const std::string& robot_id) const;
  std::vector<Simulation::Slot> Slots() const;

 private:
  struct RunningCommand {
    ArmCommand command;
    double t_start = 0;
    double t_motion_end = 0;  // last waypoint
    std::size_t next_step = 0;
    double poll = 0.01;  // s between contact checks while it runs
    double speed = 0;    // m/s, bound of the speed of any point of the arm
    std::vector<ContactEvent> contacts;
    std::string abort_reason;
    bool close_on_nothing = false;
  };
  struct ArmState {
    std::size_t record = 0;
    std::string id;
    const RobotModel* model = nullptr;
    Pose X_WB = Pose::Identity();
    std::unique_ptr<ArmProfile> profile;
    std::vector<int> arm_q, gripper_q;
    double width_per_q = 0;    // opening per unit of each gripper entry
    double gripper_speed = 0;  // m/s of opening
    double max_width = 0;
    int hand_link = -1;
    std::vector<int> finger_links;
    std::uint64_t epoch = 0, last_request = 0;
    std::optional<RunningCommand> active;
    double ramp_end = -1;
    int closing_on = -1;
    double grip_width = 0;  // width of the object the fingers close on
    int held = -1;
    double held_sink = 0;  // m the held object stood in the table when grasped
    bool dirty = false;    // activity or holdings changed since the last commit
    Pose X_LO = Pose::Identity();
    int released = -1;
    std::vector<Pose> X_WL;
    std::vector<Pose> X_WL_before;  // at the previous poll
    std::vector<std::vector<internal::ContactSphere>> spheres;
    // Per link: a sphere (link frame) around its contact spheres, and whether the
    // physics currently gives the link its contact spheres.
    std::vector<std::pair<Eigen::Vector3d, double>> link_bounds;
    std::vector<bool> link_contact;
    // What was last committed to the WorldState.
    std::vector<double> committed_q;
    double committed_width = 0;
  };
  struct ObjectBody {
    BodyContactGeometry geometry;
    Eigen::Vector3d inertia = Eigen::Vector3d::Ones();
    double bound = 0;
    bool awake = true;
    double rest = 0;
    Eigen::Vector3d w_W = Eigen::Vector3d::Zero();
    Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
    Pose committed = Pose::Identity();
    ObjectStatus committed_status = ObjectStatus::kOnTable;
    std::string committed_holder, committed_slot;
  };
  // One contact between two bodies, from its first poll to its last. Keyed by the
  // unordered pair of body names.
  struct Episode {
    ContactEvent event;
    int arm = -1;                       // the arm it counts to
    int other_arm = -1;                 // the other arm of an arm-arm contact
    std::uint64_t request[2] = {0, 0};  // what each of them was executing when it began
    bool seen = false;
  };
  struct SlotInfo {
    std::string region_id, slot_id;
    Eigen::Vector3d p_W;
  };

  // cell_simulation.cpp
  void UpdateArmPoses(ArmState& arm);
  void Rebuild(SimEvents* events = nullptr);
  void Fail(const std::string& what, SimEvents& events);
  void Step(double t, SimEvents& events);
  void Poll(double t_next, SimEvents& events);
  void Commit(SimEvents& events, std::size_t first_result);

  // cell_commands.cpp
  void Start(ArmState& arm, const ArmCommand& c);
  ExecResult ResultOf(const ArmState& arm, ExecStatus status, const std::string& reason) const;
  void Finish(ArmState& arm, ExecStatus status, const std::string& reason, SimEvents& events);
  void Abort(ArmState& arm, const std::string& reason, SimEvents& events);

  // cell_gripper.cpp
  double Width(const ArmState& arm, double t) const;
  bool InRegion(const SafeRegion& r, const Eigen::Vector3d& p) const;
  bool GraspRegion(const ArmState& arm, Pose* X_WR, Eigen::Vector3d* size,
                   Eigen::Vector3d* u_W) const;
  int ObjectBetweenFingers(const ArmState& arm, Eigen::Vector3d* closing = nullptr) const;
  void Ramp(ArmState& arm, double target);
  void Release(ArmState& arm);
  void GripperEvents(ArmState& arm, SimEvents& events);

  // cell_sleeping.cpp
  bool LinkNear(const ArmState& arm, std::size_t l, int object, double margin) const;
  bool LinkNeedsContact() const;
  void SyncObjects();
  void Classify(std::size_t i);
  std::vector<std::pair<Eigen::Vector3d, double>> MovingSpheres(double wake_margin) const;
  void SleepAndWake(double dt);

  // cell_contacts.cpp
  void CountTo(const Episode& e, int a);
  void CountToCommands(const Episode& e);
  void FlushEpisodes(int arm);
  void Monitor(SimEvents& events);

  WorldState& state;
  SimulationOptions o;
  double time = 0;
  SimStats stats;
  std::vector<std::unique_ptr<RobotModel>> models;  // per description
  std::vector<ArmState> arms;
  std::vector<ObjectBody> objs;
  std::unique_ptr<Physics> physics;
  std::vector<int> free_list;  // object indices in the physics, in its order
  std::vector<FreeBody> free;
  bool rebuild = true;
  bool drive_changed = false;
  std::unique_ptr<ContactMonitor> monitor;
  std::map<std::pair<std::string, std::string>, Episode> episodes;
  // Commands to abort at the end of the poll (a collision with --stop-on-collision); an
  // arm aborted between two contact checks would be held where the physics has passed.
  std::vector<std::pair<int, std::string>> pending_aborts;
  std::vector<SlotInfo> slots;
  double table_z = 0;

  // How close (m) a link must come to a free body to be given contact spheres; it then
  // has this much room before a rebuild, which happens once it is within the wake margin.
  static constexpr double kLinkContactMargin = 0.08;
};

}  // namespace mrtmp::world::internal
