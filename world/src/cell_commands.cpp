// A shard's commands: validated (command_check), started, finished and aborted.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "cell_simulation.h"
#include "command_check.h"

namespace mrtmp::world::internal {

Check CellSimulation::Validate(const ArmCommand& c) const {
  const int ri = state.RobotIndex(c.robot_id);
  if (ri < 0) return Fails(fmt::format("unknown robot '{}'", c.robot_id));
  const ArmState& arm = arms[ri];
  if (c.epoch < arm.epoch) {
    return Fails(
        fmt::format("stale epoch {} (the robot's commands are at epoch {})", c.epoch, arm.epoch));
  }
  if (c.epoch == arm.epoch && c.request_id <= arm.last_request) {
    return Fails(fmt::format("request {} is a duplicate or older than request {}", c.request_id,
                             arm.last_request));
  }
  if (arm.active) {
    return Fails(fmt::format("robot busy with request {}", arm.active->command.request_id));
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

void CellSimulation::Start(ArmState& arm, const ArmCommand& c) {
  arm.epoch = c.epoch;
  arm.last_request = c.request_id;
  RunningCommand a;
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
    for (std::size_t i = 0; i < arm.arm_q.size(); ++i)
      arm.profile->Set(arm.arm_q[i], std::move(knots[i]));
  }
  a.poll = std::clamp(o.max_poll_travel / std::max(speed, 1e-9), 1e-4, o.max_poll_interval);
  a.speed = speed;
  arm.active = std::move(a);
  drive_changed = true;
  state.robot(arm.record).activity = RobotActivity::kExecuting;
  state.robot(arm.record).active_request = c.request_id;
  arm.dirty = true;
}

ExecResult CellSimulation::ResultOf(const ArmState& arm, ExecStatus status,
                                    const std::string& reason) const {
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

void CellSimulation::Finish(ArmState& arm, ExecStatus status, const std::string& reason,
                            SimEvents& events) {
  FlushEpisodes(static_cast<int>(&arm - arms.data()));
  events.results.push_back(ResultOf(arm, status, reason));
  arm.active.reset();
  state.robot(arm.record).activity = RobotActivity::kIdle;
  state.robot(arm.record).active_request = 0;
  arm.dirty = true;
}

void CellSimulation::Abort(ArmState& arm, const std::string& reason, SimEvents& events) {
  // The arm stops where it is (and so do its fingers).
  for (int j = 0; j < arm.model->num_q(); ++j) arm.profile->Hold(j, time);
  if (arm.closing_on >= 0) arm.closing_on = -1;
  arm.ramp_end = -1;
  drive_changed = true;
  Finish(arm, ExecStatus::kAborted, reason, events);
}

}  // namespace mrtmp::world::internal
