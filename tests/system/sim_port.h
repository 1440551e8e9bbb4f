#pragma once

// The agents' TMP loop against the world's simulation in one process, without DDS: a
// WorldPort that senses the WorldState and executes through Simulation. For system tests
// of the loop's decisions and for benchmarks; the multi-process tests go through DDS.

#include <memory>
#include <string>
#include <vector>

#include "mrtmp/agents/tmp_loop.h"
#include "mrtmp/common/robot_description.h"
#include "mrtmp/world/simulation.h"

namespace mrtmp::testing {

class SimPort : public agents::WorldPort {
 public:
  SimPort(world::WorldState& state, world::Simulation& sim, std::string robot)
      : state_(state), sim_(sim), robot_(std::move(robot)) {}

  agents::WorldSnapshot Sense() override {
    agents::WorldSnapshot w;
    w.scene = state_.scene();
    w.scene.objects.clear();
    for (const auto& o : state_.objects()) {
      w.scene.objects.push_back(o.object);
      w.status[o.object.id] = o.status;
    }
    for (const auto& r : state_.robots()) {
      w.arms[r.robot.id] = Eigen::Map<const Eigen::VectorXd>(
          r.joints.data(), static_cast<Eigen::Index>(r.joints.size()));
      if (r.robot.id == robot_) w.held = r.held_object;
    }
    w.world_version = state_.version();
    w.sim_time = sim_.time();
    return w;
  }

  ExecOutcome Execute(const agents::ArmMotion& m) override {
    world::ArmCommand c;
    c.robot_id = robot_;
    c.epoch = 1;
    c.request_id = ++request_;
    c.joint_names = m.joint_names;
    for (std::size_t k = 0; k < m.t.size(); ++k) c.waypoints.push_back({m.t[k], m.q[k], m.qd[k], m.qdd[k]});
    for (const auto& g : m.gripper) c.gripper.push_back({g.t, g.close, g.width, g.object});
    ExecOutcome out;
    if (auto rejected = sim_.Submit(c)) {
      out.reason = rejected->reason;
      return out;
    }
    const double t0 = sim_.time();
    while (true) {
      world::SimEvents e;
      sim_.AdvanceTo(sim_.time() + 1.0 / 30, e);
      for (auto& ct : e.contacts) contacts.push_back(ct);
      for (auto& r : e.results) {
        if (r.robot_id != robot_) continue;
        out.sim_seconds = sim_.time() - t0;
        out.status = r.status == world::ExecStatus::kDone ? ExecStatus::kDone : ExecStatus::kFailed;
        out.reason = r.reason;
        return out;
      }
      if (sim_.time() - t0 > 600) {
        out.reason = "no result within 600 s of simulated time";
        return out;
      }
    }
  }

  bool Wait(double seconds) override {
    world::SimEvents e;
    sim_.AdvanceTo(sim_.time() + seconds, e);
    return true;
  }
  bool Stopped() const override {
    if (!stop_once_holding) return false;
    for (const auto& r : state_.robots()) {
      if (r.robot.id == robot_) return !r.held_object.empty();
    }
    return false;
  }

  std::vector<world::ContactEvent> contacts;
  /// Stopped as soon as the hand holds something (as when a newer allocation takes the
  /// task away right after a grasp).
  bool stop_once_holding = false;

 private:
  world::WorldState& state_;
  world::Simulation& sim_;
  std::string robot_;
  std::uint64_t request_ = 0;
};

}  // namespace mrtmp::testing
