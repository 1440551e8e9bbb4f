// Contact episodes: one contact between two bodies from its first poll to its last, counted
// to the arms and commands it concerns.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "cell_simulation.h"

namespace mrtmp::world::internal {

// An episode goes into the result of each command that was running when it began,
// with its deepest penetration so far: when it ends, or when the command ends first.
void CellSimulation::CountTo(const Episode& e, int a) {
  if (a < 0 || !arms[a].active) return;
  const std::uint64_t request = a == e.arm ? e.request[0] : e.request[1];
  if (request != 0 && arms[a].active->command.request_id == request)
    arms[a].active->contacts.push_back(e.event);
}

void CellSimulation::CountToCommands(const Episode& e) {
  CountTo(e, e.arm);
  CountTo(e, e.other_arm);
}

void CellSimulation::FlushEpisodes(int arm) {
  for (const auto& [key, e] : episodes) {
    if (e.arm == arm || e.other_arm == arm) CountTo(e, arm);
  }
}

void CellSimulation::Monitor(SimEvents& events) {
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

}  // namespace mrtmp::world::internal
