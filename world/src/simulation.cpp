#include "mrtmp/world/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "mrtmp/common/joint_spline.h"

#include "command_check.h"
#include "contact_monitor.h"
#include "physics.h"
#include "shards.h"

namespace mrtmp::world {

using internal::BodyContactGeometry;
using internal::ContactMonitor;
using internal::FreeBody;
using internal::Physics;
using internal::Touch;

const char* ExecStatusName(ExecStatus status) {
  switch (status) {
    case ExecStatus::kDone:
      return "done";
    case ExecStatus::kRejected:
      return "rejected";
    case ExecStatus::kAborted:
      return "aborted";
  }
  return "?";
}

void SimEvents::Clear() {
  results.clear();
  contacts.clear();
  changed_objects.clear();
  changed_robots.clear();
}

namespace {

constexpr double kTimeEpsilon = 1e-9;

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


BodyContactGeometry ObjectGeometry(const Shape& shape) {
  BodyContactGeometry g;
  g.has_brick = true;
  if (shape.kind == Shape::Kind::kBox) {
    g.spheres = internal::SpheresInBox(shape.box_size, Pose::Identity());
    g.brick_half = shape.box_size / 2;
  } else {
    g.spheres = internal::SpheresInCylinder(shape.radius, shape.length, Pose::Identity(), false);
    // The square inscribed in the base: the brick touches the table at its corners.
    const double a = shape.radius / std::sqrt(2.0);
    g.brick_half = {a, a, shape.length / 2};
  }
  return g;
}

Eigen::Vector3d Inertia(const Shape& s, double m) {
  if (s.kind == Shape::Kind::kBox) {
    const Eigen::Vector3d d = s.box_size.cwiseAbs2();
    return m / 12 * Eigen::Vector3d(d.y() + d.z(), d.x() + d.z(), d.x() + d.y());
  }
  const double r2 = s.radius * s.radius;
  const double side = m * (3 * r2 + s.length * s.length) / 12;
  return {side, side, m * r2 / 2};
}

bool PoseMoved(const Pose& a, const Pose& b, double dp, double da) {
  if ((a.translation() - b.translation()).norm() > dp) return true;
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() > da;
}

// One Simbody system: the arms, objects and tables of one shard (every one of them when
// the world is not sharded), writing the records of its own WorldState.
struct CellSimulation {
  WorldState& state;
  SimulationOptions o;
  double time = 0;
  SimStats stats;

  std::vector<std::unique_ptr<RobotModel>> models;  // per description

  struct Running {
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
  struct Arm {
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
    std::optional<Running> active;
    double ramp_end = -1;
    int closing_on = -1;
    double grip_width = 0;  // width of the object the fingers close on
    int held = -1;
    double held_sink = 0;  // m the held object stood in the table when grasped
    bool dirty = false;  // activity or holdings changed since the last commit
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
  std::vector<Arm> arms;

  struct Obj {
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
  std::vector<Obj> objs;

  std::unique_ptr<Physics> physics;
  std::vector<int> free_list;  // object indices in the physics, in its order
  std::vector<FreeBody> free;
  bool rebuild = true;
  bool drive_changed = false;

  std::unique_ptr<ContactMonitor> monitor;
  // One contact between two bodies, from its first poll to its last. Keyed by the
  // unordered pair of body names.
  struct Episode {
    ContactEvent event;
    int arm = -1;                       // the arm it counts to
    int other_arm = -1;                 // the other arm of an arm-arm contact
    std::uint64_t request[2] = {0, 0};  // what each of them was executing when it began
    bool seen = false;
  };
  std::map<std::pair<std::string, std::string>, Episode> episodes;
  // Commands to abort at the end of the poll (a collision with --stop-on-collision); an
  // arm aborted between two contact checks would be held where the physics has passed.
  std::vector<std::pair<int, std::string>> pending_aborts;

  struct SlotInfo {
    std::string region_id, slot_id;
    Eigen::Vector3d p_W;
  };
  std::vector<SlotInfo> slots;
  double table_z = 0;

  CellSimulation(WorldState& s, const SimulationOptions& options);

  // --- Geometry helpers -----------------------------------------------------------------

  void UpdateArmPoses(Arm& arm) {
    Eigen::VectorXd q(arm.model->num_q());
    for (int j = 0; j < q.size(); ++j) q[j] = arm.profile->Joint(j, time, 0);
    std::vector<Pose> X_BL;
    arm.model->ForwardKinematics(q, X_BL);
    arm.X_WL.resize(X_BL.size());
    for (std::size_t l = 0; l < X_BL.size(); ++l) arm.X_WL[l] = arm.X_WB * X_BL[l];
  }

  double Width(const Arm& arm, double t) const {
    if (arm.gripper_q.empty()) return 0;
    return arm.profile->Joint(arm.gripper_q.front(), t, 0) * arm.width_per_q;
  }

  bool InRegion(const SafeRegion& r, const Eigen::Vector3d& p) const {
    return PointInConvexPolygon(RectangleFootprint(r.X_WS, r.size_x / 2, r.size_y / 2),
                                p.head<2>());
  }

  // The region between the finger pads, in the world: a box (centre pose, full sides),
  // and the closing direction.
  bool GraspRegion(const Arm& arm, Pose* X_WR, Eigen::Vector3d* size, Eigen::Vector3d* u_W) const {
    if (arm.hand_link < 0 || arm.finger_links.size() != 2) return false;
    const Pose X_HW = arm.X_WL[arm.hand_link].inverse();
    Eigen::AlignedBox3d box[2];
    for (int f = 0; f < 2; ++f) {
      const int l = arm.finger_links[f];
      for (const auto& g : arm.model->links()[l].collisions) {
        const Eigen::Vector3d half = g.kind == LinkGeometry::Kind::kBox
                                         ? Eigen::Vector3d(g.box_size / 2)
                                     : g.kind == LinkGeometry::Kind::kCylinder
                                         ? Eigen::Vector3d(g.radius, g.radius, g.length / 2)
                                         : Eigen::Vector3d::Constant(g.radius);
        const Pose X_HG = X_HW * arm.X_WL[l] * g.X_LG;
        for (int c = 0; c < 8; ++c) {
          const Eigen::Vector3d corner((c & 1 ? 1 : -1) * half.x(), (c & 2 ? 1 : -1) * half.y(),
                                       (c & 4 ? 1 : -1) * half.z());
          box[f].extend(X_HG * corner);
        }
      }
    }
    if (box[0].isEmpty() || box[1].isEmpty()) return false;
    const Eigen::Vector3d d = box[1].center() - box[0].center();
    int axis = 0;
    d.cwiseAbs().maxCoeff(&axis);
    const int lo = d[axis] > 0 ? 0 : 1;
    Eigen::AlignedBox3d region = box[0].intersection(box[1]);
    // Along the closing axis: from the inner face of one finger to that of the other.
    Eigen::Vector3d mn = box[0].min().cwiseMax(box[1].min());
    Eigen::Vector3d mx = box[0].max().cwiseMin(box[1].max());
    mn[axis] = box[lo].max()[axis];
    mx[axis] = box[1 - lo].min()[axis];
    region = Eigen::AlignedBox3d(mn, mx);
    if ((mx - mn).minCoeff() <= 0) return false;
    *size = mx - mn;
    *X_WR = arm.X_WL[arm.hand_link] * Eigen::Translation3d(region.center());
    *u_W = arm.X_WL[arm.hand_link].linear().col(axis);
    return true;
  }

  // The object between the fingers that fits their opening, or -1; the fingers' closing
  // direction goes to `closing` when given.
  int ObjectBetweenFingers(const Arm& arm, Eigen::Vector3d* closing = nullptr) const {
    Pose X_WR;
    Eigen::Vector3d size, u_W;
    if (!GraspRegion(arm, &X_WR, &size, &u_W)) return -1;
    if (closing) *closing = u_W;
    const double width = Width(arm, time);
    int best = -1;
    double best_d = 1e9;
    for (std::size_t i = 0; i < objs.size(); ++i) {
      const ObjectRecord& r = state.objects()[i];
      if (r.status == ObjectStatus::kFallen || r.status == ObjectStatus::kHeld) continue;
      bool taken = false;
      for (const Arm& other : arms)
        taken = taken || (&other != &arm && other.closing_on == static_cast<int>(i));
      if (taken) continue;
      if (internal::ShapeWidthAlong(r.object.shape, r.object.X_WO, u_W) > width + 1e-3) continue;
      if (!monitor->ObjectOverlapsBox(static_cast<int>(i), r.object.X_WO, size, X_WR)) continue;
      const double d = (r.object.X_WO.translation() - X_WR.translation()).norm();
      if (d < best_d) best = static_cast<int>(i), best_d = d;
    }
    return best;
  }

  // --- Physics ----------------------------------------------------------------------------

  // How close (m) a link must come to a free body to be given contact spheres; it then
  // has this much room before a rebuild, which happens once it is within the wake margin.
  static constexpr double kLinkContactMargin = 0.08;

  bool LinkNear(const Arm& arm, std::size_t l, int object, double margin) const {
    const auto& [c_L, r] = arm.link_bounds[l];
    if (r <= 0) return false;
    const Eigen::Vector3d c = arm.X_WL[l] * c_L;
    const double d = r + objs[object].bound + margin;
    return (c - state.objects()[object].object.X_WO.translation()).squaredNorm() <= d * d;
  }

  // A link without contact spheres came close to a free body: it needs them.
  bool LinkNeedsContact() const {
    for (const Arm& arm : arms) {
      if (!arm.active && arm.ramp_end < 0) continue;
      const double margin =
          o.wake_margin + (arm.active ? arm.active->speed * o.max_poll_interval : 0.0);
      for (std::size_t l = 0; l < arm.link_bounds.size(); ++l) {
        if (arm.link_contact[l]) continue;
        for (int k : free_list) {
          if (LinkNear(arm, l, k, margin)) return true;
        }
      }
    }
    return false;
  }

  // Builds the physics again with the awake objects; `events` receives the aborted
  // commands when Simbody refuses the system (none while constructing).
  void Rebuild(SimEvents* events = nullptr) {
    free_list.clear();
    free.clear();
    for (std::size_t i = 0; i < objs.size(); ++i) {
      if (!objs[i].awake) continue;
      const ObjectRecord& r = state.objects()[i];
      FreeBody b;
      b.mass = r.object.mass;
      b.inertia = objs[i].inertia;
      b.geometry = &objs[i].geometry;
      b.X_WO = r.object.X_WO;
      b.w_W = objs[i].w_W;
      b.v_W = objs[i].v_W;
      for (std::size_t a = 0; a < arms.size(); ++a) {
        if (arms[a].held != static_cast<int>(i)) continue;
        b.held_arm = static_cast<int>(a);
        b.held_link = arms[a].hand_link;
        b.X_LO = arms[a].X_LO;
      }
      free_list.push_back(static_cast<int>(i));
      free.push_back(b);
    }
    // Arm links carry contact spheres only near a free body.
    std::vector<std::vector<bool>> contact;
    for (Arm& arm : arms) {
      for (std::size_t l = 0; l < arm.link_bounds.size(); ++l) {
        bool near = false;
        for (std::size_t k = 0; k < free_list.size() && !near; ++k) {
          near = LinkNear(arm, l, free_list[k], kLinkContactMargin);
        }
        arm.link_contact[l] = near;
      }
      // The weld of a held object needs the hand's body.
      if (arm.held >= 0) arm.link_contact[arm.hand_link] = true;
      contact.push_back(arm.link_contact);
    }
    const auto start = std::chrono::steady_clock::now();
    if (!free.empty()) {
      if (!events) {
        physics->Rebuild(free, time, contact);
      } else {
        try {
          physics->Rebuild(free, time, contact);
        } catch (const std::exception& e) {
          Fail(std::string("Simbody could not build the system: ") + e.what(), *events);
          for (auto& b : free) b.v_W.setZero(), b.w_W.setZero();
          physics->Rebuild(free, time, contact);  // at rest it builds, or the world has a bug
        }
      }
    }
    stats.rebuild_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++stats.rebuilds;
    rebuild = false;
    drive_changed = false;
  }

  // The physics failed: the moving objects stop, every command is aborted, and the system
  // is built again from the last known poses.
  void Fail(const std::string& what, SimEvents& events) {
    spdlog::error("{}; the moving objects stop and every command is aborted", what);
    for (auto& b : free) b.v_W.setZero(), b.w_W.setZero();
    for (int i : free_list) objs[i].v_W.setZero(), objs[i].w_W.setZero();
    for (Arm& arm : arms) {
      if (arm.active) Abort(arm, fmt::format("simulation failed: {}", what), events);
    }
    drive_changed = false;
    rebuild = true;
  }

  void Step(double t, SimEvents& events) {
    if (free.empty()) return;
    const auto start = std::chrono::steady_clock::now();
    try {
      if (drive_changed) physics->DriveChanged();
      drive_changed = false;
      physics->StepTo(t);
      physics->Read(free);
    } catch (const std::exception& e) {
      // Keep serving: the bodies stop where they were and every command ends.
      Fail(e.what(), events);
    }
    stats.physics_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  // --- Commands ---------------------------------------------------------------------------

  std::optional<std::string> Validate(const ArmCommand& c) const {
    const int ri = state.RobotIndex(c.robot_id);
    if (ri < 0) return fmt::format("unknown robot '{}'", c.robot_id);
    const Arm& arm = arms[ri];
    if (c.epoch < arm.epoch) {
      return fmt::format("stale epoch {} (the robot's commands are at epoch {})", c.epoch,
                         arm.epoch);
    }
    if (c.epoch == arm.epoch && c.request_id <= arm.last_request) {
      return fmt::format("request {} is a duplicate or older than request {}", c.request_id,
                         arm.last_request);
    }
    if (arm.active) {
      return fmt::format("robot busy with request {}", arm.active->command.request_id);
    }
    internal::CommandedArm facts;
    facts.id = arm.id;
    facts.model = arm.model;
    facts.arm_q = arm.arm_q;
    facts.has_gripper = !arm.gripper_q.empty();
    facts.max_width = arm.max_width;
    facts.joints.resize(static_cast<Eigen::Index>(arm.arm_q.size()));
    for (std::size_t i = 0; i < arm.arm_q.size(); ++i)
      facts.joints[static_cast<Eigen::Index>(i)] = arm.profile->Joint(arm.arm_q[i], time, 0);
    return internal::CheckCommand(
        c, facts, {o.limit_tolerance, o.start_tolerance, o.velocity_tolerance},
        [this](const std::string& id) { return state.ObjectIndex(id) >= 0; });
  }

  void Start(Arm& arm, const ArmCommand& c) {
    arm.epoch = c.epoch;
    arm.last_request = c.request_id;
    Running a;
    a.command = c;
    a.t_start = time;
    a.t_motion_end = time + (c.waypoints.empty() ? 0.0 : c.waypoints.back().time);
    // Contact checks close enough that no point of the arm moves more than
    // max_poll_travel between two of them.
    double speed = 0;
    if (!c.waypoints.empty()) {
      std::vector<std::vector<SplineKnot>> knots;
      for (std::size_t i = 0; i < arm.arm_q.size(); ++i)
        knots.push_back(internal::JointKnots(c.waypoints, static_cast<int>(i), time));
      const Eigen::VectorXd& radii = arm.model->MotionRadii();
      for (std::size_t k = 0; k + 1 < knots[0].size(); ++k) {
        double v = 0;
        for (std::size_t i = 0; i < knots.size(); ++i) {
          const auto [lo, hi] = QuinticRange(knots[i][k], knots[i][k + 1], 1);
          v += radii[arm.arm_q[i]] * std::max(-lo, hi);
        }
        speed = std::max(speed, v);
      }
      for (std::size_t i = 0; i < arm.arm_q.size(); ++i) arm.profile->Set(arm.arm_q[i], std::move(knots[i]));
    }
    a.poll = std::clamp(o.max_poll_travel / std::max(speed, 1e-9), 1e-4, o.max_poll_interval);
    a.speed = speed;
    arm.active = std::move(a);
    drive_changed = true;
    state.robot(arm.record).activity = RobotActivity::kExecuting;
    state.robot(arm.record).active_request = c.request_id;
    arm.dirty = true;
  }

  ExecResult ResultOf(const Arm& arm, ExecStatus status, const std::string& reason) const {
    ExecResult r;
    r.robot_id = arm.id;
    r.epoch = arm.active->command.epoch;
    r.request_id = arm.active->command.request_id;
    r.status = status;
    r.reason = reason;
    r.execution_time = time - arm.active->t_start;
    r.contacts = arm.active->contacts;
    return r;
  }

  void Finish(Arm& arm, ExecStatus status, const std::string& reason, SimEvents& events) {
    FlushEpisodes(static_cast<int>(&arm - arms.data()));
    events.results.push_back(ResultOf(arm, status, reason));
    arm.active.reset();
    state.robot(arm.record).activity = RobotActivity::kIdle;
    state.robot(arm.record).active_request = 0;
    arm.dirty = true;
  }

  void Abort(Arm& arm, const std::string& reason, SimEvents& events) {
    // The arm stops where it is (and so do its fingers).
    for (int j = 0; j < arm.model->num_q(); ++j) arm.profile->Hold(j, time);
    if (arm.closing_on >= 0) arm.closing_on = -1;
    arm.ramp_end = -1;
    drive_changed = true;
    Finish(arm, ExecStatus::kAborted, reason, events);
  }

  void Ramp(Arm& arm, double target) {
    const double now = Width(arm, time);
    const double duration = std::abs(target - now) / arm.gripper_speed;
    for (int j : arm.gripper_q) {
      const double q0 = arm.profile->Joint(j, time, 0);
      arm.profile->Set(
          j, {{time, q0, 0.0}, {time + std::max(duration, 1e-3), target / arm.width_per_q, 0.0}});
    }
    arm.ramp_end = time + std::max(duration, 1e-3);
    drive_changed = true;
  }

  void Release(Arm& arm) {
    if (arm.held < 0) return;
    ObjectRecord& r = state.object(arm.held);
    r.held_by.clear();
    r.status = ObjectStatus::kOnTable;
    objs[arm.held].rest = 0;
    arm.released = arm.held;
    arm.held = -1;
    arm.held_sink = 0;
    state.robot(arm.record).held_object.clear();
    arm.dirty = true;
    rebuild = true;
  }

  // Gripper actions that are due, and fingers that finished closing.
  void GripperEvents(Arm& arm, SimEvents& events) {
    if (arm.ramp_end >= 0 && time >= arm.ramp_end - kTimeEpsilon) {
      arm.ramp_end = -1;
      if (arm.closing_on >= 0) {
        const int o = arm.closing_on;
        arm.closing_on = -1;
        // The fingers must have reached the object, and it must still be between them.
        const double width = Width(arm, time);
        const std::string& id = state.objects()[o].object.id;
        if (width > arm.grip_width + 1e-3) {
          Abort(arm,
                fmt::format("close: the fingers stopped at {:.3f} m, wider than '{}' ({:.3f} m)",
                            width, id, arm.grip_width),
                events);
          return;
        }
        if (ObjectBetweenFingers(arm) != o) {
          Abort(arm, fmt::format("close: '{}' is no longer between the fingers", id), events);
          return;
        }
        // The object is welded to the hand.
        arm.held = o;
        arm.held_sink = std::max(0.0, state.scene().TableTop() -
                                          LowestPoint(state.objects()[o].object.shape,
                                                      state.objects()[o].object.X_WO));
        arm.X_LO = arm.X_WL[arm.hand_link].inverse() * state.objects()[o].object.X_WO;
        ObjectRecord& r = state.object(o);
        r.status = ObjectStatus::kHeld;
        r.held_by = arm.id;
        r.safe_slot.clear();
        objs[o].awake = true;
        state.robot(arm.record).held_object = r.object.id;
        arm.dirty = true;
        rebuild = true;
      } else if (arm.active && arm.active->close_on_nothing) {
        Abort(arm, "the gripper closed on nothing", events);
        return;
      }
    }
    if (!arm.active) return;
    Running& a = *arm.active;
    while (a.next_step < a.command.gripper.size() &&
           time >= a.t_start + a.command.gripper[a.next_step].time - kTimeEpsilon) {
      const GripperStep& g = a.command.gripper[a.next_step++];
      if (!g.close) {
        // Opening also ends a close still under way.
        arm.closing_on = -1;
        a.close_on_nothing = false;
        Release(arm);
        Ramp(arm, g.width);
        continue;
      }
      if (arm.held >= 0) {
        Abort(arm,
              fmt::format("close: the gripper already holds '{}'",
                          state.objects()[arm.held].object.id),
              events);
        return;
      }
      Eigen::Vector3d u_W = Eigen::Vector3d::Zero();
      const int o = ObjectBetweenFingers(arm, &u_W);
      if (!g.object_id.empty() && (o < 0 || state.objects()[o].object.id != g.object_id)) {
        Abort(
            arm,
            fmt::format("close: expected '{}' between the fingers, found {}", g.object_id,
                        o < 0 ? std::string("nothing") : "'" + state.objects()[o].object.id + "'"),
            events);
        return;
      }
      if (o < 0) {
        a.close_on_nothing = true;
        Ramp(arm, g.width);
        continue;
      }
      // The fingers stop at the object.
      const ObjectRecord& r = state.objects()[o];
      arm.closing_on = o;
      arm.grip_width = internal::ShapeWidthAlong(r.object.shape, r.object.X_WO, u_W);
      if (!objs[o].awake) objs[o].awake = true, rebuild = true;
      Ramp(arm, std::max(g.width, arm.grip_width));
    }
  }

  // --- Contacts -----------------------------------------------------------------------------

  // An episode goes into the result of each command that was running when it began,
  // with its deepest penetration so far: when it ends, or when the command ends first.
  void CountTo(const Episode& e, int a) {
    if (a < 0 || !arms[a].active) return;
    const std::uint64_t request = a == e.arm ? e.request[0] : e.request[1];
    if (request != 0 && arms[a].active->command.request_id == request)
      arms[a].active->contacts.push_back(e.event);
  }
  void CountToCommands(const Episode& e) {
    CountTo(e, e.arm);
    CountTo(e, e.other_arm);
  }
  void FlushEpisodes(int arm) {
    for (const auto& [key, e] : episodes) {
      if (e.arm == arm || e.other_arm == arm) CountTo(e, arm);
    }
  }

  void Monitor(SimEvents& events) {
    std::vector<internal::MonitoredArm> view(arms.size());
    for (std::size_t a = 0; a < arms.size(); ++a) {
      view[a].X_WL = &arms[a].X_WL;
      view[a].held = arms[a].held;
      view[a].held_sink = arms[a].held_sink;
      if (arms[a].closing_on >= 0) view[a].exempt.push_back(arms[a].closing_on);
      if (arms[a].released >= 0) view[a].exempt.push_back(arms[a].released);
    }
    std::vector<Pose> X_WO;
    std::vector<bool> ignore;
    for (const auto& r : state.objects()) {
      X_WO.push_back(r.object.X_WO);
      ignore.push_back(r.status == ObjectStatus::kFallen);
    }
    const std::vector<Touch> touches = monitor->Check(view, X_WO, ignore, o.held_table_depth);
    // A released object stays exempt until the fingers leave it.
    for (std::size_t a = 0; a < arms.size(); ++a) {
      const int r = arms[a].released;
      if (r >= 0 && !monitor->ArmTouchesObject(static_cast<int>(a), arms[a].X_WL, r, X_WO[r])) {
        arms[a].released = -1;
      }
    }
    for (auto& [key, e] : episodes) e.seen = false;
    for (Touch t : touches) {
      auto key = t.body_a < t.body_b ? std::make_pair(t.body_a, t.body_b)
                                     : std::make_pair(t.body_b, t.body_a);
      auto it = episodes.find(key);
      if (it == episodes.end()) {
        // An arm-arm touch counts to the arm that moves, when only one does.
        if (t.other_arm >= 0 && !arms[t.arm].active && arms[t.other_arm].active) {
          std::swap(t.arm, t.other_arm);
          std::swap(t.body_a, t.body_b);
        }
        Episode e;
        e.arm = t.arm;
        e.other_arm = t.other_arm;
        e.request[0] = arms[t.arm].active ? arms[t.arm].active->command.request_id : 0;
        e.request[1] = t.other_arm >= 0 && arms[t.other_arm].active
                           ? arms[t.other_arm].active->command.request_id
                           : 0;
        e.event.robot_id = arms[t.arm].id;
        e.event.request_id = e.request[0];
        e.event.body_a = t.body_a;
        e.event.body_b = t.body_b;
        e.event.time = time;
        e.event.depth = t.depth;
        e.event.p_W = t.p_W;
        it = episodes.emplace(key, e).first;
        // Published as it begins; the results get its deepest penetration.
        events.contacts.push_back(e.event);
        spdlog::warn("collision: {} touches {} at t = {:.3f} s", t.body_a, t.body_b, time);
        if (o.stop_on_collision) {
          for (int a : {t.arm, t.other_arm}) {
            if (a >= 0 && arms[a].active) {
              pending_aborts.push_back(
                  {a, fmt::format("collision of {} with {}", t.body_a, t.body_b)});
            }
          }
        }
      }
      it->second.seen = true;
      if (t.depth > it->second.event.depth) {
        it->second.event.depth = t.depth;
        it->second.event.p_W = t.p_W;
      }
    }
    for (auto it = episodes.begin(); it != episodes.end();) {
      if (it->second.seen) {
        ++it;
        continue;
      }
      CountToCommands(it->second);
      it = episodes.erase(it);
    }
  }

  // --- Objects ------------------------------------------------------------------------------

  void SyncObjects() {
    for (std::size_t k = 0; k < free_list.size(); ++k) {
      const int i = free_list[k];
      state.object(i).object.X_WO = free[k].X_WO;
      objs[i].v_W = free[k].v_W;
      objs[i].w_W = free[k].w_W;
    }
  }

  void Classify(std::size_t i) {
    ObjectRecord& r = state.object(i);
    if (r.status == ObjectStatus::kHeld || r.status == ObjectStatus::kFallen) return;
    const Eigen::Vector3d c = r.object.X_WO.translation();
    bool supported = state.scene().TableUnder(c.head<2>()) && c.z() > table_z - 0.05;
    std::string slot;
    for (const auto& s : state.scene().safe_regions) {
      if (!InRegion(s, c)) continue;
      supported = true;
      slot = s.id;
      // The slot whose cell holds the centre; in the margins outside every cell only the
      // region is known.
      const int k = SafeSlotAt(s, c, o.slot_spacing);
      if (k >= 0) slot = SafeSlotId(s, static_cast<std::size_t>(k));
    }
    if (!supported) {
      // Off the table and every safe region: it has fallen and leaves the simulation.
      r.status = ObjectStatus::kFallen;
      r.safe_slot.clear();
      if (objs[i].awake) objs[i].awake = false, rebuild = true;
      spdlog::warn("object {} fell off the table at ({:.3f}, {:.3f})", r.object.id, c.x(), c.y());
      return;
    }
    r.status = slot.empty() ? ObjectStatus::kOnTable : ObjectStatus::kInSafeRegion;
    r.safe_slot = slot;
  }

  // Arms that move now, and the spheres of their links in the world.
  std::vector<std::pair<Eigen::Vector3d, double>> MovingSpheres(double wake_margin) const {
    std::vector<std::pair<Eigen::Vector3d, double>> out;
    for (const Arm& arm : arms) {
      if (!arm.active && arm.ramp_end < 0) continue;
      // What a sphere moved since the last poll, it may move again before the next one.
      for (std::size_t l = 0; l < arm.spheres.size(); ++l) {
        for (const auto& s : arm.spheres[l]) {
          const Eigen::Vector3d p = arm.X_WL[l] * s.p;
          const double travel =
              arm.X_WL_before.empty() ? 0.0 : (arm.X_WL_before[l] * s.p - p).norm();
          out.push_back({p, s.radius + wake_margin + 2 * travel});
        }
      }
      const double margin = wake_margin;
      if (arm.held >= 0) {
        out.push_back(
            {state.objects()[arm.held].object.X_WO.translation(), objs[arm.held].bound + margin});
      }
    }
    return out;
  }

  void SleepAndWake(double dt) {
    if (!o.sleeping) return;
    const auto moving = MovingSpheres(o.wake_margin);
    // Contact spheres of every object in the world: a tall object's bounding sphere
    // reaches far beyond its sides, so closeness is judged sphere by sphere.
    std::vector<std::vector<std::pair<Eigen::Vector3d, double>>> object_spheres(objs.size());
    for (std::size_t i = 0; i < objs.size(); ++i) {
      const Pose& X = state.objects()[i].object.X_WO;
      for (const auto& sp : objs[i].geometry.spheres)
        object_spheres[i].push_back({X * sp.p, sp.radius});
    }
    const auto spheres_near = [&](std::size_t i, const Eigen::Vector3d& p, double r) {
      const Eigen::Vector3d c = state.objects()[i].object.X_WO.translation();
      if ((p - c).squaredNorm() > std::pow(r + objs[i].bound, 2)) return false;
      for (const auto& [q, rq] : object_spheres[i]) {
        if ((p - q).squaredNorm() <= std::pow(r + rq, 2)) return true;
      }
      return false;
    };
    const auto near_moving_arm = [&](std::size_t i) {
      for (const auto& [p, r] : moving) {
        if (spheres_near(i, p, r)) return true;
      }
      return false;
    };
    std::vector<bool> resting(objs.size(), false);
    for (std::size_t i = 0; i < objs.size(); ++i) {
      Obj& ob = objs[i];
      if (!ob.awake) continue;
      const bool still = ob.v_W.norm() < o.sleep_speed && ob.w_W.norm() < o.sleep_angular_speed;
      ob.rest = still ? ob.rest + dt : 0;
      const ObjectStatus s = state.objects()[i].status;
      resting[i] = ob.rest >= o.sleep_after && s != ObjectStatus::kHeld && !near_moving_arm(i);
      for (const Arm& arm : arms) resting[i] = resting[i] && arm.closing_on != static_cast<int>(i);
    }
    const auto close = [&](std::size_t i, std::size_t j) {
      for (const auto& [p, r] : object_spheres[j]) {
        if (spheres_near(i, p, r + o.wake_margin)) return true;
      }
      return false;
    };
    // Sleep: at rest, and nothing awake that is not at rest nearby.
    for (std::size_t i = 0; i < objs.size(); ++i) {
      if (!objs[i].awake || !resting[i]) continue;
      bool calm = true;
      for (std::size_t j = 0; j < objs.size() && calm; ++j) {
        calm = j == i || !objs[j].awake || resting[j] || !close(i, j);
      }
      if (!calm) continue;
      objs[i].awake = false;
      objs[i].v_W.setZero();
      objs[i].w_W.setZero();
      rebuild = true;
    }
    // Wake: a moving arm or a moving object comes close.
    for (std::size_t i = 0; i < objs.size(); ++i) {
      if (objs[i].awake || state.objects()[i].status == ObjectStatus::kFallen) continue;
      bool wake = near_moving_arm(i);
      for (std::size_t j = 0; j < objs.size() && !wake; ++j) {
        wake = j != i && objs[j].awake && !resting[j] && close(i, j);
      }
      if (!wake) continue;
      objs[i].awake = true;
      objs[i].rest = 0;
      rebuild = true;
    }
  }

  // --- The loop -----------------------------------------------------------------------------

  void Poll(double t_next, SimEvents& events) {
    const double dt = t_next - time;
    const double t_prev = time;
    for (Arm& arm : arms) arm.X_WL_before = arm.X_WL;
    Step(t_next, events);
    // The contact checks of fast arms in between: the arms where they were, the objects
    // where the last poll left them (they move far less than an arm in a poll interval).
    double sub = dt;
    for (const Arm& arm : arms) {
      if (arm.active) sub = std::min(sub, arm.active->poll);
    }
    const int n = static_cast<int>(std::ceil(dt / sub - 1e-9));
    for (int k = 1; k < n; ++k) {
      time = t_prev + dt * k / n;
      for (Arm& arm : arms) UpdateArmPoses(arm);
      Monitor(events);
    }
    time = t_next;
    ++stats.polls;
    for (Arm& arm : arms) UpdateArmPoses(arm);
    SyncObjects();
    for (Arm& arm : arms) GripperEvents(arm, events);
    Monitor(events);
    for (const auto& [a, reason] : pending_aborts) {
      if (arms[a].active) Abort(arms[a], reason, events);
    }
    pending_aborts.clear();
    for (std::size_t i = 0; i < objs.size(); ++i) {
      if (objs[i].awake) Classify(i);
    }
    SleepAndWake(dt);
    if (!rebuild && LinkNeedsContact()) rebuild = true;
    for (Arm& arm : arms) {
      if (!arm.active) continue;
      const bool gripper_done =
          arm.ramp_end < 0 && arm.active->next_step >= arm.active->command.gripper.size();
      if (time >= arm.active->t_motion_end - kTimeEpsilon && gripper_done) {
        Finish(arm, ExecStatus::kDone, "", events);
      }
    }
    if (rebuild) Rebuild(&events);
  }

  void AdvanceTo(double t_target, SimEvents& events) {
    const std::size_t first_result = events.results.size();
    while (time < t_target - kTimeEpsilon) {
      const double dt = o.max_poll_interval;
      double t_next = t_target;
      for (const Arm& arm : arms) {
        if (arm.ramp_end > time) t_next = std::min(t_next, arm.ramp_end);
        if (!arm.active) continue;
        const Running& a = *arm.active;
        if (a.next_step < a.command.gripper.size()) {
          t_next = std::min(t_next,
                            std::max(time + 1e-6, a.t_start + a.command.gripper[a.next_step].time));
        }
        if (a.t_motion_end > time) t_next = std::min(t_next, a.t_motion_end);
      }
      if (!Active()) {
        // Nothing moves: time passes without physics.
        time = t_target;
        break;
      }
      Poll(std::min(t_next, time + dt), events);
    }
    Commit(events, first_result);
    stats.awake_objects = static_cast<int>(free_list.size());
  }

  bool Active() const {
    for (const Arm& arm : arms) {
      if (arm.active || arm.ramp_end >= 0) return true;
    }
    return !free_list.empty() || rebuild;
  }

  // A new world version for whatever changed since the last commit.
  void Commit(SimEvents& events, std::size_t first_result) {
    std::vector<std::size_t> changed_objects, changed_robots;
    for (std::size_t i = 0; i < objs.size(); ++i) {
      const ObjectRecord& r = state.objects()[i];
      const Obj& ob = objs[i];
      if (r.status != ob.committed_status || r.held_by != ob.committed_holder ||
          r.safe_slot != ob.committed_slot ||
          PoseMoved(r.object.X_WO, ob.committed, o.pose_tolerance, o.angle_tolerance)) {
        changed_objects.push_back(i);
      }
    }
    for (std::size_t a = 0; a < arms.size(); ++a) {
      Arm& arm = arms[a];
      RobotRecord& rr = state.robot(arm.record);
      for (int j = 0; j < arm.model->num_q(); ++j) {
        rr.joints[j] = arm.profile->Joint(j, time, 0);
        rr.velocities[j] = arm.profile->Joint(j, time, 1);
      }
      rr.gripper_opening = GripperOpening(arm.model->description(), rr.joints);
      bool moved = std::abs(rr.gripper_opening - arm.committed_width) > 1e-5;
      for (std::size_t j = 0; j < rr.joints.size() && !moved; ++j) {
        moved = std::abs(rr.joints[j] - arm.committed_q[j]) > 1e-5;
      }
      if (moved || arm.dirty) changed_robots.push_back(a);
    }
    bool results = events.results.size() > first_result;
    if (changed_objects.empty() && changed_robots.empty() && !results) return;
    const std::uint64_t v = state.Bump();
    for (std::size_t i : changed_objects) {
      ObjectRecord& r = state.object(i);
      r.version = v;
      objs[i].committed = r.object.X_WO;
      objs[i].committed_status = r.status;
      objs[i].committed_holder = r.held_by;
      objs[i].committed_slot = r.safe_slot;
      events.changed_objects.push_back(i);
    }
    for (std::size_t a = first_result; a < events.results.size(); ++a) {
      events.results[a].world_version = v;
      const int ri = state.RobotIndex(events.results[a].robot_id);
      if (ri >= 0 &&
          std::find(changed_robots.begin(), changed_robots.end(), ri) == changed_robots.end()) {
        changed_robots.push_back(ri);
      }
    }
    for (std::size_t a : changed_robots) {
      RobotRecord& rr = state.robot(arms[a].record);
      rr.version = v;
      arms[a].committed_q = rr.joints;
      arms[a].committed_width = rr.gripper_opening;
      arms[a].dirty = false;
      events.changed_robots.push_back(a);
    }
  }

  std::optional<ExecResult> Submit(const ArmCommand& command) {
    if (auto reason = Validate(command)) {
      ExecResult r;
      r.robot_id = command.robot_id;
      r.epoch = command.epoch;
      r.request_id = command.request_id;
      r.status = ExecStatus::kRejected;
      r.reason = *reason;
      r.world_version = state.version();
      return r;
    }
    Start(arms[state.RobotIndex(command.robot_id)], command);
    return std::nullopt;
  }

  void AbortAll(const std::string& reason, SimEvents& events) {
    const std::size_t first = events.results.size();
    for (auto& arm : arms) {
      if (arm.active) Abort(arm, reason, events);
    }
    Commit(events, first);
  }

  bool AbortRobot(const std::string& robot_id, const std::string& reason, SimEvents& events) {
    const int ri = state.RobotIndex(robot_id);
    if (ri < 0 || !arms[ri].active) return false;
    const std::size_t first = events.results.size();
    Abort(arms[ri], reason, events);
    Commit(events, first);
    return true;
  }

  SimStats Stats() const {
    SimStats s = stats;
    s.integration_steps = physics->steps();
    s.realizations = physics->realizations();
    return s;
  }

  std::vector<std::string> ArmJointNames(const std::string& robot_id) const {
    const int ri = state.RobotIndex(robot_id);
    std::vector<std::string> names;
    if (ri < 0) return names;
    const auto& arm = arms[ri];
    for (int j : arm.arm_q) names.push_back(arm.model->description().joints[j].name);
    return names;
  }

  std::vector<Simulation::Slot> Slots() const {
    std::vector<Simulation::Slot> out;
    for (const auto& sl : slots) out.push_back({sl.region_id, sl.slot_id, sl.p_W, ""});
    for (const auto& r : state.objects()) {
      if (r.status != ObjectStatus::kInSafeRegion) continue;
      for (auto& sl : out) {
        if (sl.slot_id == r.safe_slot) sl.object_id = r.object.id;
      }
    }
    return out;
  }
};

CellSimulation::CellSimulation(WorldState& s, const SimulationOptions& options)
    : state(s), o(options) {
  CellSimulation& m = *this;
  m.time = options.start_time;
  const Scene& scene = state.scene();
  // Scene validation keeps every table's top at this height.
  m.table_z = scene.TableTop();
  for (const auto& s : scene.safe_regions) {
    const double z = s.X_WS.translation().z();
    if (std::abs(z - m.table_z) > 1e-3) {
      throw ConfigError(
          scene.source, s.origin.field.empty() ? "safe_regions" : s.origin.field + ".pose",
          fmt::format("z = {}", z),
          fmt::format(
              "the world simulates one support plane: a safe region's surface must be at the "
              "table top's height ({})",
              m.table_z));
    }
    const auto points = SafeSlots(s, options.slot_spacing);
    for (std::size_t k = 0; k < points.size(); ++k)
      m.slots.push_back({s.id, SafeSlotId(s, k), points[k]});
  }
  for (const auto& d : state.descriptions()) m.models.push_back(std::make_unique<RobotModel>(d));

  std::vector<internal::PhysicsArm> physics_arms;
  std::vector<const RobotModel*> monitor_models;
  std::vector<std::string> ids;
  m.arms.resize(state.robots().size());
  for (std::size_t a = 0; a < state.robots().size(); ++a) {
    const RobotRecord& rr = state.robots()[a];
    Arm& arm = m.arms[a];
    arm.record = a;
    arm.id = rr.robot.id;
    arm.model = m.models[rr.description_index].get();
    arm.X_WB = rr.robot.X_WB;
    arm.profile = std::make_unique<ArmProfile>(rr.joints);
    const RobotDescription& d = arm.model->description();
    for (int j = 0; j < arm.model->num_q(); ++j) {
      const ActuatedJoint& aj = d.joints[j];
      if (aj.type != ActuatedJoint::Type::kPrismatic) {
        arm.arm_q.push_back(j);
        continue;
      }
      arm.gripper_q.push_back(j);
      double share = 1;
      for (double mlt : aj.mimic_multipliers) share += mlt;
      arm.width_per_q += share;
      arm.max_width += share * aj.upper;
      const double speed = aj.velocity * share;
      arm.gripper_speed = arm.gripper_speed == 0 ? speed : std::min(arm.gripper_speed, speed);
    }
    if (arm.gripper_speed <= 0) arm.gripper_speed = 0.1;
    // The hand is the parent of the finger joints; the fingers their children.
    for (const auto& j : arm.model->joints()) {
      if (j.type != ModelJoint::Type::kPrismatic) continue;
      arm.hand_link = j.parent_link;
      arm.finger_links.push_back(j.child_link);
    }
    arm.spheres = internal::LinkSpheres(*arm.model);
    for (const auto& link : arm.spheres) {
      Eigen::AlignedBox3d box;
      for (const auto& sp : link) box.extend(sp.p);
      double r = 0;
      for (const auto& sp : link) r = std::max(r, (sp.p - box.center()).norm() + sp.radius);
      arm.link_bounds.push_back(
          {link.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(box.center()),
           link.empty() ? 0.0 : r});
    }
    arm.link_contact.assign(arm.spheres.size(), false);
    arm.committed_q = rr.joints;
    arm.committed_width = rr.gripper_opening;
    m.UpdateArmPoses(arm);
    monitor_models.push_back(arm.model);
    ids.push_back(arm.id);
  }
  for (const Arm& arm : m.arms) {
    physics_arms.push_back({arm.model, arm.X_WB, arm.profile.get(), &arm.spheres});
  }
  internal::PhysicsOptions po;
  po.stiffness = options.stiffness;
  po.table_stiffness = options.table_stiffness;
  po.dissipation = options.dissipation;
  po.static_friction = options.static_friction;
  po.dynamic_friction = options.dynamic_friction;
  po.viscous_friction = options.viscous_friction;
  po.transition_velocity = options.transition_velocity;
  po.accuracy = options.accuracy;
  m.physics = std::make_unique<Physics>(po, m.table_z, std::move(physics_arms));
  m.monitor = std::make_unique<ContactMonitor>(scene, monitor_models, ids);

  m.objs.resize(state.objects().size());
  for (std::size_t i = 0; i < m.objs.size(); ++i) {
    const ObjectRecord& r = state.objects()[i];
    Obj& ob = m.objs[i];
    ob.geometry = ObjectGeometry(r.object.shape);
    ob.inertia = Inertia(r.object.shape, r.object.mass);
    ob.bound = internal::BoundingRadius(r.object.shape);
    ob.committed = r.object.X_WO;
    ob.committed_status = r.status;
    ob.committed_holder = r.held_by;
    ob.committed_slot = r.safe_slot;
    // Every object starts awake and settles; the sleeping ones then leave the dynamics.
    ob.awake = true;
    m.Classify(i);
  }
  // A world restarted from its journal: what an arm held, it holds again, where it was.
  for (Arm& arm : m.arms) {
    const std::string& held = state.robots()[arm.record].held_object;
    if (held.empty()) continue;
    const int o = state.ObjectIndex(held);
    arm.held = o;
    arm.X_LO = arm.X_WL[arm.hand_link].inverse() * state.objects()[o].object.X_WO;
    arm.dirty = true;
  }
  m.Rebuild();
}

}  // namespace

namespace {

// What a shard's records share with the world's: everything that changes.
void CopyDynamic(const ObjectRecord& from, ObjectRecord& to) {
  to.object.X_WO = from.object.X_WO;
  to.status = from.status;
  to.held_by = from.held_by;
  to.safe_slot = from.safe_slot;
}

void CopyDynamic(const RobotRecord& from, RobotRecord& to) {
  to.joints = from.joints;
  to.velocities = from.velocities;
  to.gripper_opening = from.gripper_opening;
  to.held_object = from.held_object;
  to.activity = from.activity;
  to.active_request = from.active_request;
}

}  // namespace

// The world's simulation: one CellSimulation per shard, each with a WorldState of its own
// shard scene, whose changes it copies into the world's state under one new version.
struct Simulation::Impl {
  struct Part {
    internal::Shard shard;
    std::vector<std::string> tables;
    std::unique_ptr<WorldState> state;
    std::unique_ptr<CellSimulation> sim;
  };
  WorldState& state;
  SimulationOptions o;
  double time = 0;
  std::vector<Part> parts;
  std::vector<std::size_t> part_of_object_index, part_of_robot_index;

  Impl(WorldState& s, const SimulationOptions& options) : state(s), o(options), time(o.start_time) {
    part_of_object_index.resize(state.objects().size());
    part_of_robot_index.resize(state.robots().size());
    for (auto& shard : internal::PlanShards(state, o.shard_cells)) {
      Part p;
      p.state = std::make_unique<WorldState>(internal::ShardScene(state, shard));
      for (std::size_t k = 0; k < shard.objects.size(); ++k) {
        CopyDynamic(state.objects()[shard.objects[k]], p.state->object(k));
      }
      for (std::size_t k = 0; k < shard.robots.size(); ++k) {
        CopyDynamic(state.robots()[shard.robots[k]], p.state->robot(k));
      }
      for (std::size_t t : shard.tables) p.tables.push_back(state.scene().tables[t].id);
      for (std::size_t i : shard.objects) part_of_object_index[i] = parts.size();
      for (std::size_t i : shard.robots) part_of_robot_index[i] = parts.size();
      p.shard = std::move(shard);
      p.sim = std::make_unique<CellSimulation>(*p.state, o);
      // Building it classified the objects (a shard's records start as the world's).
      for (std::size_t k = 0; k < p.shard.objects.size(); ++k) {
        CopyDynamic(p.state->objects()[k], state.object(p.shard.objects[k]));
      }
      parts.push_back(std::move(p));
    }
  }

  // The part that simulates a robot; the first for an unknown one (it rejects its commands
  // as any part would).
  std::size_t IndexOf(const std::string& robot_id) const {
    const int ri = state.RobotIndex(robot_id);
    return ri < 0 ? 0 : part_of_robot_index[ri];
  }
  Part& PartOf(const std::string& robot_id) { return parts[IndexOf(robot_id)]; }
  const Part& PartOf(const std::string& robot_id) const { return parts[IndexOf(robot_id)]; }

  // Runs `what` on every part with events of its own, and takes what changed into the
  // world's state under one new version (also when a part throws: what the parts before
  // it did is theirs already).
  template <typename F>
  void Each(SimEvents& events, F&& what) {
    std::vector<SimEvents> got(parts.size());
    std::vector<bool> moved(parts.size(), false);
    std::size_t k = 0;
    try {
      for (; k < parts.size(); ++k) {
        moved[k] = parts[k].sim->Active();
        what(parts[k], got[k]);
      }
    } catch (...) {
      moved[k] = true;
      Take(got, moved, k + 1, events);
      throw;
    }
    Take(got, moved, parts.size(), events);
  }

  void Take(std::vector<SimEvents>& got, const std::vector<bool>& moved, std::size_t n,
            SimEvents& events) {
    bool changed = false;
    for (std::size_t k = 0; k < n; ++k) {
      changed = changed || !got[k].results.empty() || !got[k].changed_objects.empty() ||
                !got[k].changed_robots.empty();
    }
    const std::uint64_t v = changed ? state.Bump() : state.version();
    for (std::size_t k = 0; k < n; ++k) {
      const Part& p = parts[k];
      // Below the tolerances a change makes no new version, but the state is current
      // (the journal, the trace and the report read it), as one system keeps it.
      if (moved[k]) {
        for (std::size_t i = 0; i < p.shard.objects.size(); ++i)
          CopyDynamic(p.state->objects()[i], state.object(p.shard.objects[i]));
        for (std::size_t i = 0; i < p.shard.robots.size(); ++i)
          CopyDynamic(p.state->robots()[i], state.robot(p.shard.robots[i]));
      }
      for (std::size_t i : got[k].changed_objects) {
        ObjectRecord& r = state.object(p.shard.objects[i]);
        CopyDynamic(p.state->objects()[i], r);
        r.version = v;
        events.changed_objects.push_back(p.shard.objects[i]);
      }
      for (std::size_t i : got[k].changed_robots) {
        RobotRecord& r = state.robot(p.shard.robots[i]);
        CopyDynamic(p.state->robots()[i], r);
        r.version = v;
        events.changed_robots.push_back(p.shard.robots[i]);
      }
      for (auto& r : got[k].results) {
        r.world_version = v;
        events.results.push_back(std::move(r));
      }
      for (auto& c : got[k].contacts) events.contacts.push_back(std::move(c));
    }
  }
};

Simulation::Simulation(WorldState& state, const SimulationOptions& options)
    : impl_(std::make_unique<Impl>(state, options)) {}

Simulation::~Simulation() = default;

std::optional<std::string> Simulation::Validate(const ArmCommand& command) const {
  return impl_->PartOf(command.robot_id).sim->Validate(command);
}

std::optional<ExecResult> Simulation::Submit(const ArmCommand& command) {
  Impl::Part& p = impl_->PartOf(command.robot_id);
  auto rejected = p.sim->Submit(command);
  if (rejected) {
    rejected->world_version = impl_->state.version();
    return rejected;
  }
  // The arm executes from now on, as its record says (the next version stamps it).
  const int k = p.state->RobotIndex(command.robot_id);
  CopyDynamic(p.state->robots()[k], impl_->state.robot(p.shard.robots[k]));
  return std::nullopt;
}

void Simulation::AdvanceTo(double t, SimEvents& events) {
  impl_->Each(events, [&](Impl::Part& p, SimEvents& e) { p.sim->AdvanceTo(t, e); });
  impl_->time = std::max(impl_->time, t);
}

void Simulation::AbortAll(const std::string& reason, SimEvents& events) {
  impl_->Each(events, [&](Impl::Part& p, SimEvents& e) { p.sim->AbortAll(reason, e); });
}

bool Simulation::Abort(const std::string& robot_id, const std::string& reason, SimEvents& events) {
  Impl::Part& target = impl_->PartOf(robot_id);
  bool ran = false;
  impl_->Each(events, [&](Impl::Part& p, SimEvents& e) {
    if (&p == &target) ran = p.sim->AbortRobot(robot_id, reason, e);
  });
  return ran;
}

double Simulation::time() const { return impl_->time; }

bool Simulation::Active() const {
  return std::any_of(impl_->parts.begin(), impl_->parts.end(),
                     [](const Impl::Part& p) { return p.sim->Active(); });
}

const SimulationOptions& Simulation::options() const { return impl_->o; }

SimStats Simulation::stats() const {
  SimStats s;
  for (const auto& p : impl_->parts) {
    const SimStats q = p.sim->Stats();
    s.integration_steps += q.integration_steps;
    s.realizations += q.realizations;
    s.polls = std::max(s.polls, q.polls);
    s.rebuilds += q.rebuilds;
    s.awake_objects += q.awake_objects;
    s.physics_seconds += q.physics_seconds;
    s.rebuild_seconds += q.rebuild_seconds;
  }
  return s;
}

std::vector<std::string> Simulation::ArmJointNames(const std::string& robot_id) const {
  return impl_->PartOf(robot_id).sim->ArmJointNames(robot_id);
}

std::vector<Simulation::Slot> Simulation::Slots() const {
  // In the scene's order of safe regions, as one system would list them.
  std::vector<Slot> all;
  for (const auto& p : impl_->parts) {
    for (auto& s : p.sim->Slots()) all.push_back(std::move(s));
  }
  std::vector<Slot> out;
  for (const auto& region : impl_->state.scene().safe_regions) {
    for (const auto& s : all) {
      if (s.region_id == region.id) out.push_back(s);
    }
  }
  return out;
}

std::vector<std::vector<std::string>> Simulation::Shards() const {
  std::vector<std::vector<std::string>> out;
  for (const auto& p : impl_->parts) out.push_back(p.tables);
  return out;
}

const std::vector<std::string>& Simulation::CellsOfObject(std::size_t i) const {
  return impl_->parts[impl_->part_of_object_index.at(i)].tables;
}

const std::vector<std::string>& Simulation::CellsOfRobot(std::size_t i) const {
  return impl_->parts[impl_->part_of_robot_index.at(i)].tables;
}

std::vector<CellRead> CellReads(const WorldState& state, const Simulation& simulation,
                                bool scoped) {
  const Scene& scene = state.scene();
  std::vector<CellRead> out;
  for (const auto& t : scene.tables) {
    Scene read = scene;
    read.objects.clear();
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const auto& of = simulation.CellsOfObject(i);
      if (!scoped || std::find(of.begin(), of.end(), t.id) != of.end())
        read.objects.push_back(scene.objects[i]);
    }
    CellRead r{t.id, read.objects.size(), SceneDigest(read), FixedSceneDigest(read), {}};
    for (const auto& shard : simulation.Shards()) {
      if (std::find(shard.begin(), shard.end(), t.id) == shard.end()) continue;
      for (const auto& c : shard) {
        if (c != t.id) r.simulated_with.push_back(c);
      }
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace mrtmp::world
