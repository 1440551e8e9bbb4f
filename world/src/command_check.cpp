#include "command_check.h"

#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace mrtmp::world::internal {

namespace {

bool Finite(const Eigen::VectorXd& v) { return v.allFinite(); }

}  // namespace

std::vector<SplineKnot> JointKnots(const std::vector<JointWaypoint>& wps, int j, double t0) {
  std::vector<SplineKnot> k;
  for (const auto& w : wps) {
    k.push_back({t0 + w.time, w.q[j], w.qd.size() ? w.qd[j] : 0.0, w.qdd.size() ? w.qdd[j] : 0.0});
  }
  if (!wps.empty() && wps.front().qd.size() == 0) {
    for (std::size_t i = 1; i + 1 < k.size(); ++i) {
      const double h0 = k[i].t - k[i - 1].t;
      const double h1 = k[i + 1].t - k[i].t;
      const double d0 = (k[i].q - k[i - 1].q) / h0;
      const double d1 = (k[i + 1].q - k[i].q) / h1;
      k[i].v = d0 * d1 <= 0 ? 0.0 : 3 * (h0 + h1) / ((2 * h1 + h0) / d0 + (h1 + 2 * h0) / d1);
    }
  }
  if (!wps.empty() && wps.front().qdd.size() == 0) FillAccelerations(k);
  return k;
}

Check CheckCommand(const ArmCommand& c, const CommandedArm& arm, const CommandTolerances& t,
                   const std::function<bool(const std::string&)>& object_known) {
  const RobotModel& model = *arm.model;
  std::vector<std::string> names;
  for (int j : arm.arm_q) names.push_back(model.description().joints[j].name);
  if (c.joint_names != names) {
    return Fails(fmt::format("joint_names must be the arm's joints [{}], got [{}]",
                             fmt::join(names, ", "), fmt::join(c.joint_names, ", ")));
  }
  if (c.waypoints.empty() && c.gripper.empty()) return Fails("empty command");
  const int n = static_cast<int>(arm.arm_q.size());
  double prev = -1;
  for (std::size_t k = 0; k < c.waypoints.size(); ++k) {
    const JointWaypoint& w = c.waypoints[k];
    if (!std::isfinite(w.time) || w.time < 0)
      return Fails(fmt::format("waypoint {}: bad time {}", k, w.time));
    if (w.time <= prev) {
      return Fails(
          fmt::format("waypoint {}: time {} is not after the previous one ({})", k, w.time, prev));
    }
    prev = w.time;
    if (w.q.size() != n)
      return Fails(fmt::format("waypoint {}: {} positions for {} joints", k, w.q.size(), n));
    if (!Finite(w.q)) return Fails(fmt::format("waypoint {}: a position is not finite", k));
    if (w.qd.size() != 0 && w.qd.size() != n) {
      return Fails(fmt::format("waypoint {}: {} velocities for {} joints", k, w.qd.size(), n));
    }
    if ((w.qd.size() == 0) != (c.waypoints.front().qd.size() == 0)) {
      return Fails(fmt::format("waypoint {}: velocities given for some waypoints only", k));
    }
    if (!Finite(w.qd)) return Fails(fmt::format("waypoint {}: a velocity is not finite", k));
    if (w.qdd.size() != 0 && (w.qdd.size() != n || w.qd.size() == 0)) {
      return Fails(fmt::format("waypoint {}: {} accelerations for {} joints and {} velocities", k,
                               w.qdd.size(), n, w.qd.size()));
    }
    if ((w.qdd.size() == 0) != (c.waypoints.front().qdd.size() == 0)) {
      return Fails(fmt::format("waypoint {}: accelerations given for some waypoints only", k));
    }
    if (!Finite(w.qdd)) return Fails(fmt::format("waypoint {}: an acceleration is not finite", k));
    for (int i = 0; i < n; ++i) {
      const int j = arm.arm_q[i];
      if (w.q[i] < model.lower()[j] - t.limit ||
          w.q[i] > model.upper()[j] + t.limit) {
        return Fails(
            fmt::format("waypoint {}: joint {} at {:.6g} is outside its limits [{:.6g}, {:.6g}]", k,
                        names[i], w.q[i], model.lower()[j], model.upper()[j]));
      }
    }
  }
  if (!c.waypoints.empty()) {
    const JointWaypoint& first = c.waypoints.front();
    for (int i = 0; i < n; ++i) {
      const double now = arm.joints[i];
      if (std::abs(first.q[i] - now) > t.start) {
        return Fails(fmt::format(
            "the first waypoint puts joint {} at {:.6g} but the arm is at {:.6g} (tolerance "
            "{:.3g})",
            names[i], first.q[i], now, t.start));
      }
    }
    for (const auto* w : {&c.waypoints.front(), &c.waypoints.back()}) {
      if ((w->qd.size() && w->qd.cwiseAbs().maxCoeff() > 1e-3) ||
          (w->qdd.size() && w->qdd.cwiseAbs().maxCoeff() > 1e-3)) {
        return Fails(
            "the first and the last waypoint must be at rest (zero velocities and "
            "accelerations)");
      }
    }
    // The motion the world would execute: the extremes of each segment's velocity and
    // position are found exactly (QuinticRange).
    for (int i = 0; i < n; ++i) {
      const int j = arm.arm_q[i];
      const auto knots = JointKnots(c.waypoints, i, 0.0);
      const double vmax = model.velocity()[j] * (1 + t.velocity);
      for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
        const auto [v_lo, v_hi] = QuinticRange(knots[k], knots[k + 1], 1);
        if (std::max(-v_lo, v_hi) > vmax) {
          return Fails(fmt::format(
              "joint {} would move at {:.4g} rad/s between t = {:.4g} and {:.4g} s, beyond its "
              "limit {:.4g}",
              names[i], std::max(-v_lo, v_hi), knots[k].t, knots[k + 1].t, model.velocity()[j]));
        }
        const auto [q_lo, q_hi] = QuinticRange(knots[k], knots[k + 1], 0);
        if (q_lo < model.lower()[j] - t.limit ||
            q_hi > model.upper()[j] + t.limit) {
          return Fails(fmt::format(
              "joint {} would reach {:.6g} between t = {:.4g} and {:.4g} s, outside its limits",
              names[i], q_lo < model.lower()[j] - t.limit ? q_lo : q_hi, knots[k].t,
              knots[k + 1].t));
        }
      }
    }
  }
  double prev_step = 0;
  const double end = c.waypoints.empty() ? 0.0 : c.waypoints.back().time;
  for (std::size_t k = 0; k < c.gripper.size(); ++k) {
    const GripperStep& g = c.gripper[k];
    if (!arm.has_gripper) return Fails(fmt::format("robot '{}' has no gripper", c.robot_id));
    if (!std::isfinite(g.time) || g.time < prev_step || g.time > end + kTimeEpsilon) {
      return Fails(fmt::format(
          "gripper action {}: time {} must be in [{}, {}] and not before the previous one", k,
          g.time, prev_step, end));
    }
    prev_step = g.time;
    if (!std::isfinite(g.width) || g.width < 0 || g.width > arm.max_width + 1e-9) {
      return Fails(
          fmt::format("gripper action {}: width {} is outside [0, {}]", k, g.width, arm.max_width));
    }
    if (!g.object_id.empty() && !object_known(g.object_id)) {
      return Fails(fmt::format("gripper action {}: unknown object '{}'", k, g.object_id));
    }
  }
  return Ok{};
}

}  // namespace mrtmp::world::internal
