// The gripper: the region between the finger pads, closing on an object, holding and
// releasing it.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "cell_simulation.h"

namespace mrtmp::world::internal {

double CellSimulation::Width(const ArmState& arm, double t) const {
  if (arm.gripper_q.empty()) return 0;
  return arm.profile->Joint(arm.gripper_q.front(), t, 0) * arm.width_per_q;
}

bool CellSimulation::InRegion(const SafeRegion& r, const Eigen::Vector3d& p) const {
  return PointInConvexPolygon(RectangleFootprint(r.X_WS, r.size_x / 2, r.size_y / 2), p.head<2>());
}

// The region between the finger pads, in the world: a box (centre pose, full sides),
// and the closing direction.
bool CellSimulation::GraspRegion(const ArmState& arm, Pose* X_WR, Eigen::Vector3d* size,
                                 Eigen::Vector3d* u_W) const {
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
int CellSimulation::ObjectBetweenFingers(const ArmState& arm, Eigen::Vector3d* closing) const {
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
    for (const ArmState& other : arms)
      taken = taken || (&other != &arm && other.closing_on == static_cast<int>(i));
    if (taken) continue;
    if (internal::ShapeWidthAlong(r.object.shape, r.object.X_WO, u_W) > width + 1e-3) continue;
    if (!monitor->ObjectOverlapsBox(static_cast<int>(i), r.object.X_WO, size, X_WR)) continue;
    const double d = (r.object.X_WO.translation() - X_WR.translation()).norm();
    if (d < best_d) best = static_cast<int>(i), best_d = d;
  }
  return best;
}

void CellSimulation::Ramp(ArmState& arm, double target) {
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

void CellSimulation::Release(ArmState& arm) {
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
void CellSimulation::GripperEvents(ArmState& arm, SimEvents& events) {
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
      arm.held_sink =
          std::max(0.0, state.scene().TableTop() - LowestPoint(state.objects()[o].object.shape,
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
  RunningCommand& a = *arm.active;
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
      Abort(
          arm,
          fmt::format("close: the gripper already holds '{}'", state.objects()[arm.held].object.id),
          events);
      return;
    }
    Eigen::Vector3d u_W = Eigen::Vector3d::Zero();
    const int o = ObjectBetweenFingers(arm, &u_W);
    if (!g.object_id.empty() && (o < 0 || state.objects()[o].object.id != g.object_id)) {
      Abort(arm,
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

}  // namespace mrtmp::world::internal
