// The motion layer's pick query (MotionLayer, motion_layer.h).
#include <fmt/ranges.h>

#include "motion_layer_internal.h"

namespace mrtmp::agents {

QueryResult MotionLayer::PlanPickUncached(const WorldSnapshot& world, const std::string& object) {
  const auto t0 = std::chrono::steady_clock::now();
  const Impl& m = *impl_;
  QueryResult r;
  const SceneObject* o = world.scene.FindObject(object);
  if (!o) {
    r.detail = "no object '" + object + "'";
    return r;
  }
  if (auto it = world.status.find(object);
      it != world.status.end() && it->second != ObjectStatus::kOnTable) {
    r.detail = fmt::format("{} is {}, not on the table", object, ObjectStatusName(it->second));
    return r;
  }
  if (!world.held.empty()) {
    r.detail = "the hand already holds " + world.held;
    return r;
  }
  const auto here = world.arms.find(self_.id);
  if (here == world.arms.end()) {
    r.detail = "the arm's state is unknown";
    return r;
  }
  auto with = m.Checker(*this, world, {});
  auto without = m.Checker(*this, world, {object});
  const Pose X_BW = self_.X_WB.inverse();
  // Why nothing was planned: the failure of the grasp that came farthest (IK, pre-grasp,
  // approach, lift, transit), the latest among equals.
  std::string last = "no grasp angle is reachable";
  int last_stage = 0;
  int branches = 0;  // of the grasp being tried
  const auto failed = [&](int stage, std::string why) {
    spdlog::debug("pick {} branch {}: {}", object, branches, why);
    if (stage < last_stage) return;
    last_stage = stage;
    last = std::move(why);
  };
  const auto [grasps, why_none] = Grasps(*o);
  if (grasps.empty() && !why_none.empty()) last = why_none;
  bool any_reachable = false;
  int tried_transits = 0;
  // The hand stays as open as it is until it closes on the object.
  const Eigen::VectorXd& start = here->second;
  MotionPlanner near(model_, without->Clone(), options_.tool_link, options_.planner);
  MotionPlanner far(model_, with->Clone(), options_.tool_link, options_.planner);
  bool transits_spent = false;
  for (const motion::Grasp& grasp : grasps) {
    if (transits_spent) break;
    const motion::Grasp* g = &grasp;
    const double angle = g->angle;
    const char* family = motion::GraspFamilyName(g->family);
    // The grasp among the other objects (the fingers go around this one), on each of
    // the arm's branches that reaches it: one blocked on its way leaves the others.
    const auto accept_at = [&](const Eigen::VectorXd& q) { return without->IsStateValid(q); };
    const auto accept_pre = [&](const Eigen::VectorXd& q) { return with->IsStateValid(q); };
    branches = 0;
    bool planned = false;
    near.ik().ForEachSolution(X_BW * g->X_WG, start, options_.ik_seeds, accept_at, 0.3, options_.ik,
                              [&](const Eigen::VectorXd& at) {
      if (++branches > options_.ik_branches) return false;
      const auto pre = near.ik().Solve(X_BW * g->X_WPre, at, options_.ik, accept_pre);
      if (pre.status != motion::IkStatus::kSolved) {
        failed(1, fmt::format("{} pre-grasp at {:.2f} rad: {}", family, angle,
                              motion::IkStatusName(pre.status)));
        return true;
      }
      any_reachable = true;
      ++r.plans;
      PlanResult approach = near.PlanLinear(pre.q, X_BW * g->X_WG);
      // Partly planned among all objects: the planned part is timed under `far`'s
      // checker, the last stretch in under `near`'s.
      std::size_t planned_part = 0;  // states of approach.path planned under `far`
      if (approach.status != PlanStatus::kSolved && options_.short_plan_budget > 0) {
        // Planned, with the object an obstacle, to where the fingers are about to reach
        // it; the last stretch straight in (a planned one might sweep the fingers through
        // the object).
        const std::string straight = approach.detail;
        Pose X_WN = g->X_WG;
        X_WN.translation() -= kFinalApproach * g->X_WG.rotation().col(2);
        ++r.plans;
        const PlanResult to_near = far.Plan(
            PlanRequest{pre.q, std::nullopt, X_BW * X_WN, options_.short_plan_budget});
        r.timed_out = r.timed_out || to_near.status == PlanStatus::kTimedOut;
        PlanResult in;
        if (to_near.status == PlanStatus::kSolved) {
          ++r.plans;
          in = near.PlanLinear(to_near.path.back(), X_BW * g->X_WG);
        }
        if (to_near.status == PlanStatus::kSolved && in.status == PlanStatus::kSolved) {
          approach = to_near;
          planned_part = to_near.path.size();
          approach.path.insert(approach.path.end(), in.path.begin() + 1, in.path.end());
        } else {
          approach.detail =
              straight + "; planned: " +
              (to_near.status != PlanStatus::kSolved
                   ? std::string(motion::PlanStatusName(to_near.status)) + " " + to_near.detail
                   : "the last " + std::to_string(static_cast<int>(kFinalApproach * 100)) +
                         " cm: " + in.detail);
        }
      }
      if (approach.status != PlanStatus::kSolved) {
        failed(2, fmt::format("{} approach at {:.2f} rad: {}", family, angle, approach.detail));
        return true;
      }
      // Lift with the object in the hand: straight up where that line is free, else up
      // and back along the way the hand came (where an arm folded near its base has no
      // room to rise), else planned to those poses with the object attached.
      // Straight, the object is taken shorter at both ends (only the bottom touches);
      // planned, its top and sides are kept (it may pass under a shelf).
      const double sink = world.scene.TableTop() - LowestPoint(o->shape, o->X_WO);
      const auto held = without->CloneWorld();
      held->Attach(object, ShrunkVertically(o->shape, o->X_WO, options_.padding, sink),
                   options_.tool_link, g->X_TO, m.touching);
      MotionPlanner lifting(model_, held->Clone(), options_.tool_link, options_.planner);
      std::optional<MotionPlanner> lifting_planned;
      // Up the full lift height; up and half or all of the way back along the approach;
      // up less (a third: clear of the table, the transit does the rest).
      const Eigen::Vector3d back = -g->X_WG.rotation().col(2) * options_.grasp.pregrasp_distance;
      const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ() * options_.grasp.lift_height;
      std::vector<Pose> lifts(4, g->X_WLift);
      lifts[1].translation() += 0.5 * back;
      lifts[2].translation() += back;
      lifts[3].translation() += (2.0 / 3.0) * down;
      PlanResult lift;
      bool lift_planned = false;
      std::vector<std::string> lift_failures;
      const int lift_rounds = options_.short_plan_budget > 0 ? 2 : 1;  // straight, planned
      for (int planned_lift = 0; planned_lift < lift_rounds && lift.status != PlanStatus::kSolved;
           ++planned_lift) {
        for (const Pose& X_WL : lifts) {
          ++r.plans;
          if (planned_lift == 1 && !lifting_planned) {
            Pose X_OS;
            const Shape trimmed = TrimmedBelow(o->shape, o->X_WO, options_.padding, sink, &X_OS);
            auto kept = without->CloneWorld();
            kept->Attach(object, trimmed, options_.tool_link, g->X_TO * X_OS, m.touching);
            lifting_planned.emplace(model_, std::move(kept), options_.tool_link, options_.planner);
          }
          lift = planned_lift == 0
                     ? lifting.PlanLinear(approach.path.back(), X_BW * X_WL)
                     : lifting_planned->Plan(PlanRequest{approach.path.back(), std::nullopt,
                                                         X_BW * X_WL, options_.short_plan_budget});
          r.timed_out = r.timed_out || lift.status == PlanStatus::kTimedOut;
          if (lift.status == PlanStatus::kSolved) {
            lift_planned = planned_lift == 1;
            break;
          }
          lift_failures.push_back(
              (planned_lift == 0 ? "" : std::string("planned: ") +
                                            motion::PlanStatusName(lift.status) + " ") +
              lift.detail);
        }
      }
      if (lift.status != PlanStatus::kSolved) {
        failed(3, fmt::format("lift from the {} grasp at {:.2f} rad: {}", family, angle,
                              lift_failures.front()));
        spdlog::debug("pick {} branch {}: lift at {:.2f} rad: {}", object, branches, angle,
                      fmt::join(lift_failures, "; "));
        return true;
      }
      // At most a few transits per query: each costs up to the planning budget.
      if (tried_transits >= options_.max_transits) {
        transits_spent = true;
        return false;
      }
      ++tried_transits;
      ++r.plans;
      const PlanResult transit =
          far.Plan(PlanRequest{start, pre.q, std::nullopt, options_.plan_budget});
      r.timed_out = r.timed_out || transit.status == PlanStatus::kTimedOut;
      if (transit.status != PlanStatus::kSolved) {
        failed(4, fmt::format("transit to the {} pre-grasp at {:.2f} rad: {} {}", family, angle,
                              motion::PlanStatusName(transit.status), transit.detail));
        return true;
      }
      ArmMotion& mo = r.motion;
      for (int j : m.arm) mo.joint_names.push_back(model_->description().joints[j].name);
      m.Append(mo, transit.path, options_.dt, options_, &far.checker());
      if (planned_part > 0) {
        const auto split = approach.path.begin() + static_cast<std::ptrdiff_t>(planned_part);
        m.Append(mo, {approach.path.begin(), split}, options_.dt, options_, &far.checker());
        m.Append(mo, {split - 1, approach.path.end()}, options_.dt, options_, &near.checker());
      } else {
        m.Append(mo, approach.path, options_.dt, options_, &near.checker());
      }
      m.Grip(mo, true, 0.0, object, options_.settle);
      m.Append(mo, lift.path, options_.dt, options_,
               lift_planned ? &lifting_planned->checker() : &lifting.checker());
      mo.held = mo.held_after = object;
      mo.X_TH = g->X_TO;
      mo.held_radius = ShapeRadius(o->shape);
      mo.padding = options_.padding;
      spdlog::debug("pick {}: {} grasp at {:.2f} rad on branch {}, approach {}, lift {}", object,
                    family, angle, branches, planned_part > 0 ? "planned" : "straight",
                    lift_planned ? "planned" : "straight");
      r.status = QueryStatus::kPlanned;
      r.angle = angle;
      r.family = g->family;
      r.X_TO = g->X_TO;
      planned = true;
      return false;
    }, {WithJointsOf(home_, start, m.arm)});
    if (planned) {
      r.planning_s = SecondsSince(t0);
      return r;
    }
    if (branches == 0) {
      failed(0, fmt::format("{} grasp at {:.2f} rad: no collision-free IK solution", family, angle));
    }
  }
  r.planning_s = SecondsSince(t0);
  // Is it out of reach, or is something in the way?
  const GraspObstruction obstruction = GraspBlockers(world, object);
  r.blockers = obstruction.movable;
  if (!r.blockers.empty()) {
    r.status = QueryStatus::kBlocked;
    r.detail = fmt::format("every grasp of {} touches other objects ({})", object, last);
    r.planning_s = SecondsSince(t0);
    return r;
  }
  if (!any_reachable) last = (grasps.empty() ? "no grasp: " : "no grasp is reachable: ") + last;
  if (!obstruction.unmovable.empty()) {
    // Reached without the objects, blocked by ones no one may move: say which.
    last += fmt::format("; grasps the arm reaches touch objects that may not be moved: {}",
                        fmt::join(obstruction.unmovable, ", "));
  }
  r.status = QueryStatus::kInfeasible;
  r.detail = last;
  return r;
}

}  // namespace mrtmp::agents
