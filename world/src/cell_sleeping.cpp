// Sleeping objects: those at rest with nothing moving near them leave the dynamics and
// wake when an arm or a moving object comes near.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "cell_simulation.h"

namespace mrtmp::world::internal {

bool CellSimulation::LinkNear(const ArmState& arm, std::size_t l, int object, double margin) const {
  const auto& [c_L, r] = arm.link_bounds[l];
  if (r <= 0) return false;
  const Eigen::Vector3d c = arm.X_WL[l] * c_L;
  const double d = r + objs[object].bound + margin;
  return (c - state.objects()[object].object.X_WO.translation()).squaredNorm() <= d * d;
}

// A link without contact spheres came close to a free body: it needs them.
bool CellSimulation::LinkNeedsContact() const {
  for (const ArmState& arm : arms) {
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

void CellSimulation::SyncObjects() {
  for (std::size_t k = 0; k < free_list.size(); ++k) {
    const int i = free_list[k];
    state.object(i).object.X_WO = free[k].X_WO;
    objs[i].v_W = free[k].v_W;
    objs[i].w_W = free[k].w_W;
  }
}

void CellSimulation::Classify(std::size_t i) {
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
std::vector<std::pair<Eigen::Vector3d, double>> CellSimulation::MovingSpheres(
    double wake_margin) const {
  std::vector<std::pair<Eigen::Vector3d, double>> out;
  for (const ArmState& arm : arms) {
    if (!arm.active && arm.ramp_end < 0) continue;
    // What a sphere moved since the last poll, it may move again before the next one.
    for (std::size_t l = 0; l < arm.spheres.size(); ++l) {
      for (const auto& s : arm.spheres[l]) {
        const Eigen::Vector3d p = arm.X_WL[l] * s.p;
        const double travel = arm.X_WL_before.empty() ? 0.0 : (arm.X_WL_before[l] * s.p - p).norm();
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

void CellSimulation::SleepAndWake(double dt) {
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
    ObjectBody& ob = objs[i];
    if (!ob.awake) continue;
    const bool still = ob.v_W.norm() < o.sleep_speed && ob.w_W.norm() < o.sleep_angular_speed;
    ob.rest = still ? ob.rest + dt : 0;
    const ObjectStatus s = state.objects()[i].status;
    resting[i] = ob.rest >= o.sleep_after && s != ObjectStatus::kHeld && !near_moving_arm(i);
    for (const ArmState& arm : arms)
      resting[i] = resting[i] && arm.closing_on != static_cast<int>(i);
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

}  // namespace mrtmp::world::internal
