// A shard's Simbody system: its construction, the physics, the poll loop and the commit of
// what changed into its WorldState.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "cell_simulation.h"
#include "command_check.h"
#include "shards.h"

namespace mrtmp::world::internal {

namespace {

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

}  // namespace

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
    ArmState& arm = m.arms[a];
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
  for (const ArmState& arm : m.arms) {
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
    ObjectBody& ob = m.objs[i];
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
  for (ArmState& arm : m.arms) {
    const std::string& held = state.robots()[arm.record].held_object;
    if (held.empty()) continue;
    const int o = state.ObjectIndex(held);
    arm.held = o;
    arm.X_LO = arm.X_WL[arm.hand_link].inverse() * state.objects()[o].object.X_WO;
    arm.dirty = true;
  }
  m.Rebuild();
}

void CellSimulation::UpdateArmPoses(ArmState& arm) {
  Eigen::VectorXd q(arm.model->num_q());
  for (int j = 0; j < q.size(); ++j) q[j] = arm.profile->Joint(j, time, 0);
  std::vector<Pose> X_BL;
  arm.model->ForwardKinematics(q, X_BL);
  arm.X_WL.resize(X_BL.size());
  for (std::size_t l = 0; l < X_BL.size(); ++l) arm.X_WL[l] = arm.X_WB * X_BL[l];
}

// Builds the physics again with the awake objects; `events` receives the aborted
// commands when Simbody refuses the system (none while constructing).
void CellSimulation::Rebuild(SimEvents* events) {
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
  // ArmState links carry contact spheres only near a free body.
  std::vector<std::vector<bool>> contact;
  for (ArmState& arm : arms) {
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
void CellSimulation::Fail(const std::string& what, SimEvents& events) {
  spdlog::error("{}; the moving objects stop and every command is aborted", what);
  for (auto& b : free) b.v_W.setZero(), b.w_W.setZero();
  for (int i : free_list) objs[i].v_W.setZero(), objs[i].w_W.setZero();
  for (ArmState& arm : arms) {
    if (arm.active) Abort(arm, fmt::format("simulation failed: {}", what), events);
  }
  drive_changed = false;
  rebuild = true;
}

void CellSimulation::Step(double t, SimEvents& events) {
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

void CellSimulation::Poll(double t_next, SimEvents& events) {
  const double dt = t_next - time;
  const double t_prev = time;
  for (ArmState& arm : arms) arm.X_WL_before = arm.X_WL;
  Step(t_next, events);
  // The contact checks of fast arms in between: the arms where they were, the objects
  // where the last poll left them (they move far less than an arm in a poll interval).
  double sub = dt;
  for (const ArmState& arm : arms) {
    if (arm.active) sub = std::min(sub, arm.active->poll);
  }
  const int n = static_cast<int>(std::ceil(dt / sub - 1e-9));
  for (int k = 1; k < n; ++k) {
    time = t_prev + dt * k / n;
    for (ArmState& arm : arms) UpdateArmPoses(arm);
    Monitor(events);
  }
  time = t_next;
  ++stats.polls;
  for (ArmState& arm : arms) UpdateArmPoses(arm);
  SyncObjects();
  for (ArmState& arm : arms) GripperEvents(arm, events);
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
  for (ArmState& arm : arms) {
    if (!arm.active) continue;
    const bool gripper_done =
        arm.ramp_end < 0 && arm.active->next_step >= arm.active->command.gripper.size();
    if (time >= arm.active->t_motion_end - kTimeEpsilon && gripper_done) {
      Finish(arm, ExecStatus::kDone, "", events);
    }
  }
  if (rebuild) Rebuild(&events);
}

void CellSimulation::AdvanceTo(double t_target, SimEvents& events) {
  const std::size_t first_result = events.results.size();
  while (time < t_target - kTimeEpsilon) {
    const double dt = o.max_poll_interval;
    double t_next = t_target;
    for (const ArmState& arm : arms) {
      if (arm.ramp_end > time) t_next = std::min(t_next, arm.ramp_end);
      if (!arm.active) continue;
      const RunningCommand& a = *arm.active;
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

bool CellSimulation::Active() const {
  for (const ArmState& arm : arms) {
    if (arm.active || arm.ramp_end >= 0) return true;
  }
  return !free_list.empty() || rebuild;
}

// A new world version for whatever changed since the last commit.
void CellSimulation::Commit(SimEvents& events, std::size_t first_result) {
  std::vector<std::size_t> changed_objects, changed_robots;
  for (std::size_t i = 0; i < objs.size(); ++i) {
    const ObjectRecord& r = state.objects()[i];
    const ObjectBody& ob = objs[i];
    if (r.status != ob.committed_status || r.held_by != ob.committed_holder ||
        r.safe_slot != ob.committed_slot ||
        PoseMoved(r.object.X_WO, ob.committed, o.pose_tolerance, o.angle_tolerance)) {
      changed_objects.push_back(i);
    }
  }
  for (std::size_t a = 0; a < arms.size(); ++a) {
    ArmState& arm = arms[a];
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

ExecResult Rejection(const ArmCommand& command, std::string reason) {
  ExecResult r;
  r.robot_id = command.robot_id;
  r.epoch = command.epoch;
  r.request_id = command.request_id;
  r.status = ExecStatus::kRejected;
  r.reason = std::move(reason);
  return r;
}

std::optional<ExecResult> CellSimulation::Submit(const ArmCommand& command) {
  if (const Check valid = Validate(command); !valid) {
    ExecResult r = Rejection(command, valid.error());
    r.world_version = state.version();
    return r;
  }
  Start(arms[state.RobotIndex(command.robot_id)], command);
  return std::nullopt;
}

void CellSimulation::AbortAll(const std::string& reason, SimEvents& events) {
  const std::size_t first = events.results.size();
  for (auto& arm : arms) {
    if (arm.active) Abort(arm, reason, events);
  }
  Commit(events, first);
}

bool CellSimulation::AbortRobot(const std::string& robot_id, const std::string& reason,
                                SimEvents& events) {
  const int ri = state.RobotIndex(robot_id);
  if (ri < 0 || !arms[ri].active) return false;
  const std::size_t first = events.results.size();
  Abort(arms[ri], reason, events);
  Commit(events, first);
  return true;
}

SimStats CellSimulation::Stats() const {
  SimStats s = stats;
  s.integration_steps = physics->steps();
  s.realizations = physics->realizations();
  return s;
}

std::vector<std::string> CellSimulation::ArmJointNames(const std::string& robot_id) const {
  const int ri = state.RobotIndex(robot_id);
  std::vector<std::string> names;
  if (ri < 0) return names;
  const auto& arm = arms[ri];
  for (int j : arm.arm_q) names.push_back(arm.model->description().joints[j].name);
  return names;
}

std::vector<Simulation::Slot> CellSimulation::Slots() const {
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

}  // namespace mrtmp::world::internal
