// The motion layer's place query (MotionLayer, motion_layer.h).
#include <fmt/ranges.h>

#include "motion_layer_internal.h"

namespace mrtmp::agents {

QueryResult MotionLayer::PlanPlaceUncached(const WorldSnapshot& world, const std::string& object,
                                           const Pose& X_TO,
                                           const std::optional<Eigen::VectorXd>& start,
                                           bool may_set_aside) {
  const auto t0 = std::chrono::steady_clock::now();
  const Impl& m = *impl_;
  QueryResult r;
  const SceneObject* o = world.scene.FindObject(object);
  const auto here = world.arms.find(self_.id);
  if (!o || (!start && here == world.arms.end())) {
    r.detail = o ? "the arm's state is unknown" : "no object '" + object + "'";
    return r;
  }
  const Eigen::VectorXd q0 = start ? *start : here->second;
  std::vector<const SafeRegion*> regions;
  for (const auto& s : world.scene.safe_regions) regions.push_back(&s);
  const Eigen::Vector3d base = self_.X_WB.translation();
  // This robot's own regions (those no other robot stands nearer to) first, nearest first:
  // a neighbour's region is the neighbour's room.
  const auto own = [&](const SafeRegion* r) {
    const double d = (r->X_WS.translation() - base).norm();
    for (const auto& other : world.scene.robots) {
      if (other.id != self_.id && (r->X_WS.translation() - other.X_WB.translation()).norm() < d)
        return false;
    }
    return true;
  };
  std::sort(regions.begin(), regions.end(), [&](const SafeRegion* a, const SafeRegion* b) {
    if (own(a) != own(b)) return own(a);
    return (a->X_WS.translation() - base).norm() < (b->X_WS.translation() - base).norm();
  });
  auto checker = m.Checker(*this, world, {object});
  // Carried at full size; set down shortened (it touches the slot at the end).
  const auto held = checker->CloneWorld(), setting = checker->CloneWorld();
  held->Attach(object, o->shape, options_.tool_link, X_TO, m.touching);
  setting->Attach(object, Shrunk(o->shape, options_.padding), options_.tool_link, X_TO, m.touching);
  MotionPlanner carry(model_, held->Clone(), options_.tool_link, options_.planner);
  MotionPlanner lower(model_, setting->Clone(), options_.tool_link, options_.planner);
  const Pose X_BW = self_.X_WB.inverse();
  std::string last = "every safe-region slot is taken";
  int n_taken = 0, n_unreachable = 0;
  int tried = 0;
  // Plans setting the object down on `spot`: kPlanned fills r; false when the arm does
  // not reach it with any hand pose.
  // The hand poses that set the object down on `spot`, in the order they are tried.
  // Primitives look the same upside down: a hand that grasped turned over may set the
  // object down turned over. Spots near the base are reached with the approach turned
  // from the radial.
  const auto placements = [&](const Eigen::Vector3d& spot) {
    std::vector<motion::Placement> out;
    for (double turn : kPlaceTurns) {
      for (const Pose& X : {X_TO, Pose(X_TO * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))})
        out.push_back(motion::MakePlacement(*o, X, spot, self_.X_WB, options_.grasp, turn));
    }
    return out;
  };
  const auto accept = [&](const Eigen::VectorXd& q) { return held->IsStateValid(q); };
  const auto pre_grasp = [&](const motion::Placement& p) {
    return carry.ik().Solve(X_BW * p.X_WPre, q0, options_.ik, accept);
  };
  enum class Try { kPlanned, kUnreachable, kFailed };
  const auto attempt = [&](const Eigen::Vector3d& spot, const std::string& name) {
    // Every hand pose the arm reaches is tried until one sets the object down and backs
    // off clear of the neighbours.
    std::optional<PlanResult> down_ok, up_ok;
    // What the retreat was checked with when it is one straight line (else it stops at
    // its waypoints, unchecked after timing: parts of it were planned around the object).
    std::unique_ptr<motion::CollisionChecker> up_checker;
    bool reached = false;
    for (const motion::Placement& p : placements(spot)) {
      if (down_ok || tried >= 30) break;
      const motion::IkResult pre = pre_grasp(p);
      if (pre.status != motion::IkStatus::kSolved) continue;
      reached = true;
      ++tried;
      ++r.plans;
      PlanResult down = lower.PlanLinear(pre.q, X_BW * p.X_WG);
      if (down.status != PlanStatus::kSolved) {
        last = fmt::format("setting down on {}: {}", name, down.detail);
        continue;
      }
      // Back off upwards without the object; it stands where it was set (not yet an
      // obstacle in `checker`), between the open fingers.
      MotionPlanner away(model_, checker->Clone(), options_.tool_link, options_.planner);
      const Eigen::VectorXd open = m.WithOpening(down.path.back(), options_.grasp.max_opening);
      ++r.plans;
      PlanResult up = away.PlanLinear(open, X_BW * p.X_WPre);
      bool straight_up = true;  // one straight line, checked by `away`
      if (up.status != PlanStatus::kSolved) {
        // Else straight back along the approach, out from around the object; else back
        // as far as the fingers clear it, then planned up, the object an obstacle now.
        const std::string straight = up.detail;
        const Eigen::Vector3d approach = p.X_WG.rotation().col(2);
        Pose X_WBack = p.X_WG;
        X_WBack.translation() -= options_.grasp.pregrasp_distance * approach;
        ++r.plans;
        up = away.PlanLinear(open, X_BW * X_WBack);
        if (up.status != PlanStatus::kSolved && options_.short_plan_budget > 0) {
          Pose X_WOut = p.X_WG;
          X_WOut.translation() -= kFinalApproach * approach;
          ++r.plans;
          PlanResult out = away.PlanLinear(open, X_BW * X_WOut);
          if (out.status == PlanStatus::kSolved) {
            WorldSnapshot placed = world;
            placed.held.clear();
            placed.status[object] = ObjectStatus::kInSafeRegion;
            for (auto& other : placed.scene.objects) {
              if (other.id == object) other.X_WO = p.X_WG * X_TO;
            }
            MotionPlanner around(model_, m.Checker(*this, placed, {}), options_.tool_link,
                                 options_.planner);
            ++r.plans;
            const PlanResult rest = around.Plan(PlanRequest{
                out.path.back(), std::nullopt, X_BW * p.X_WPre, options_.short_plan_budget});
            r.timed_out = r.timed_out || rest.status == PlanStatus::kTimedOut;
            if (rest.status == PlanStatus::kSolved) {
              up = out;
              up.path.insert(up.path.end(), rest.path.begin() + 1, rest.path.end());
              straight_up = false;
            }
          }
        }
        if (up.status != PlanStatus::kSolved) {
          last = fmt::format("backing off from {}: {}; straight back: {}", name, straight,
                             up.detail);
          continue;
        }
      }
      down_ok = std::move(down);
      up_checker = straight_up ? away.checker().Clone() : nullptr;
      up_ok = std::move(up);
    }
    if (!reached) {
      last = fmt::format("{} is out of reach", name);
      return Try::kUnreachable;
    }
    if (!down_ok) return Try::kFailed;
    const PlanResult& down = *down_ok;
    const PlanResult& up = *up_ok;
    ++r.plans;
    const PlanResult transit =
        carry.Plan(PlanRequest{q0, down.path.front(), std::nullopt, options_.plan_budget});
    r.timed_out = r.timed_out || transit.status == PlanStatus::kTimedOut;
    if (transit.status != PlanStatus::kSolved) {
      last = fmt::format("carrying to {}: {} {}", name, motion::PlanStatusName(transit.status),
                         transit.detail);
      return Try::kFailed;
    }
    ArmMotion& mo = r.motion;
    for (int j : m.arm) mo.joint_names.push_back(model_->description().joints[j].name);
    mo.held = object;
    mo.X_TH = X_TO;
    mo.held_radius = ShapeRadius(o->shape);
    m.Append(mo, transit.path, options_.dt, options_, &carry.checker());
    m.Append(mo, down.path, options_.dt, options_, &lower.checker());
    m.Grip(mo, false, options_.grasp.max_opening, "", options_.settle);
    std::vector<Eigen::VectorXd> up_path = up.path;
    m.Append(mo, up_path, options_.dt, options_, up_checker.get());
    mo.padding = options_.padding;
    r.status = QueryStatus::kPlanned;
    r.slot = name;
    r.planning_s = SecondsSince(t0);
    return Try::kPlanned;
  };
  const auto& targets = world.scene.targets;
  const bool is_target = std::find(targets.begin(), targets.end(), object) != targets.end();
  std::map<const SafeRegion*, std::set<int>> taken_in;
  for (const SafeRegion* region : regions) {
    std::set<int>& taken = taken_in[region];
    for (const auto& other : world.scene.objects) {
      if (other.id == object) continue;
      const int k = SafeSlotAt(*region, other.X_WO.translation());
      // Anything standing in a slot's cell takes the slot.
      if (k >= 0 && LowestPoint(other.shape, other.X_WO) < region->X_WS.translation().z() + 0.05)
        taken.insert(k);
    }
  }
  // The last free slots of this robot's own regions that it reaches are kept for the
  // targets still on the table that this robot may deliver (a target is never set aside
  // on the table), one more than there are such targets (a slot the IK reaches may still
  // have its neighbours in the way of setting down); blockers go to the table then.
  // Those it may deliver are the ones within its reach sphere (RobotModel::Reach, a bound:
  // every target allocated to it is among them); the others' robots keep their own
  // regions' slots. Counted only as far as needed (IK per slot).
  std::size_t waiting = 1;
  const Table& own_table = world.scene.NearestTable(self_.X_WB.translation().head<2>());
  const Eigen::Vector3d p_W_reach = self_.X_WB * model_->Reach().p_B;
  for (const SceneObject* on : world.OnTable()) {
    if (std::find(targets.begin(), targets.end(), on->id) == targets.end()) continue;
    // Targets of other work cells never come here.
    const Table* under = world.scene.TableUnder(on->X_WO.translation().head<2>());
    if (under && under != &own_table) continue;
    const double d = (on->X_WO.translation() - p_W_reach).norm() - ShapeRadius(on->shape);
    waiting += d <= model_->Reach().radius;
  }
  const auto reaches = [&](const Eigen::Vector3d& spot) {
    for (const motion::Placement& p : placements(spot))
      if (pre_grasp(p).status == motion::IkStatus::kSolved) return true;
    return false;
  };
  // Only what may be set aside on the table leaves the last slots to the targets.
  const bool may_keep = may_set_aside && !is_target;
  std::size_t free_own = 0;
  for (const SafeRegion* region : regions) {
    if (!may_keep || free_own > waiting || !own(region)) continue;
    const auto slots = SafeSlots(*region);
    for (std::size_t k = 0; k < slots.size() && free_own <= waiting; ++k) {
      if (!taken_in[region].count(static_cast<int>(k)) && reaches(slots[k])) ++free_own;
    }
  }
  const bool keep_slots = may_keep && free_own <= waiting;
  for (const SafeRegion* region : regions) {
    if (keep_slots) break;
    const auto slots = SafeSlots(*region);
    std::vector<std::size_t> order(slots.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    // Farthest from the robot first: the hand comes from the robot's side, where the
    // slots are still free.
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return (slots[a] - base).norm() > (slots[b] - base).norm();
    });
    const std::set<int>& taken = taken_in[region];
    for (std::size_t k : order) {
      if (taken.count(static_cast<int>(k))) {
        ++n_taken;
        continue;
      }
      if (tried >= 30) break;
      const Try t = attempt(slots[k], "slot " + SafeSlotId(*region, k));
      if (t == Try::kPlanned) {
        r.slot = SafeSlotId(*region, k);
        return r;
      }
      if (t == Try::kUnreachable) ++n_unreachable;
    }
  }
  const std::string slots_note =
      keep_slots
          ? fmt::format(
                "the {} free slots of this robot's regions are kept for the "
                "{} targets on the table",
                free_own, waiting)
          : fmt::format("{} ({} slots taken, {} out of reach)", last, n_taken, n_unreachable);
  if (is_target || !may_set_aside) {
    r.detail = slots_note;  // a target is picked into a safe region, never set aside
    r.planning_s = SecondsSince(t0);
    return r;
  }
  // Every slot this arm reaches is taken: the object is set aside on the table, off the
  // ways to the targets, so that it blocks none of them again.
  int spots_tried = 0;
  for (const Eigen::Vector3d& spot : TableSpots(world, object, self_.X_WB.translation())) {
    if (++spots_tried > 8) break;
    if (spots_tried == 1) tried = 0;  // the table spots have a budget of their own
    if (attempt(spot, fmt::format("table spot ({:.2f}, {:.2f})", spot.x(), spot.y())) ==
        Try::kPlanned)
      return r;
  }
  r.detail = spots_tried == 0 ? slots_note + "; no free table spot off the targets' ways"
                              : slots_note + "; on the table: " + last;
  r.planning_s = SecondsSince(t0);
  return r;
}

}  // namespace mrtmp::agents
