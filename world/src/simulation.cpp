#include "mrtmp/world/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "mrtmp/common/joint_spline.h"

#include "cell_simulation.h"
#include "shards.h"

namespace mrtmp::world {

using internal::CellSimulation;

void SimEvents::Clear() {
  results.clear();
  contacts.clear();
  changed_objects.clear();
  changed_robots.clear();
}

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

Check Simulation::Validate(const ArmCommand& command) const {
  return impl_->PartOf(command.robot_id).sim->Validate(command);
}

std::optional<ExecResult> Simulation::Submit(const ArmCommand& command) {
  // A restarted world's versions start at a higher multiple of 2^32: a command stamped
  // below that was sent to its predecessor, and its agent may have given it up already
  // (released its claim on seeing the restart), so running it could meet another arm.
  if ((command.world_version >> 32) < (impl_->state.version() >> 32)) {
    ExecResult r = internal::Rejection(
        command, fmt::format("sent to an earlier world: made against world version {}, this "
                             "world's versions start at {}",
                             command.world_version, (impl_->state.version() >> 32) << 32));
    r.world_version = impl_->state.version();
    return r;
  }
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
