#include "mrtmp/agents/tmp_loop.h"

#include <algorithm>
#include <chrono>
#include <deque>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "mrtmp/common/clock.h"

namespace mrtmp::agents {

namespace {

using Clock = std::chrono::steady_clock;

bool OnTable(const WorldSnapshot& w, const std::string& id) {
  auto it = w.status.find(id);
  return w.scene.FindObject(id) && (it == w.status.end() || it->second == ObjectStatus::kOnTable);
}

}  // namespace

ClearingWalk ClearingCandidates(
    const std::string& target,
    const std::function<std::vector<std::string>(const std::string&)>& blockers_of,
    const std::function<bool(const std::string&)>& may_move, int max_explored,
    int max_candidates, std::set<std::string> seen) {
  seen.insert(target);
  std::deque<std::string> queue = {target};
  std::vector<std::string> free_ones, blocked_ones;
  int explored = 0;
  while (!queue.empty() && explored < max_explored) {
    const std::string id = queue.front();
    queue.pop_front();
    ++explored;
    const std::vector<std::string> blockers = blockers_of(id);
    if (id != target) (blockers.empty() ? free_ones : blocked_ones).push_back(id);
    for (const auto& b : blockers) {
      if (!seen.insert(b).second || !may_move(b)) continue;
      queue.push_back(b);
    }
  }
  ClearingWalk out;
  out.candidates = std::move(free_ones);
  out.candidates.insert(out.candidates.end(), queue.begin(), queue.end());
  out.candidates.insert(out.candidates.end(), blocked_ones.begin(), blocked_ones.end());
  out.exhausted = queue.empty() && static_cast<int>(out.candidates.size()) < max_candidates;
  if (static_cast<int>(out.candidates.size()) > max_candidates) out.candidates.resize(max_candidates);
  return out;
}

const std::map<std::string, int>& KnownActions() {
  static const std::map<std::string, int> actions = {{"pick", 1}, {"place", 1}, {"home", 0}};
  return actions;
}

nlohmann::json TmpStatsToJson(const TmpStats& st) {
  return {{"network_depth", st.depth},
          {"task_planning_s", st.task_planning_s()},
          {"and_or_graph_s", st.graph_s},
          {"network_search_s", st.search_s},
          {"motion_planning_attempts", st.motion_attempts},
          {"motion_failures", st.motion_failures},
          {"motion_queries_cached", st.cached_queries},
          {"motion_planning_s", st.motion_s},
          {"execution_attempts", st.executions},
          {"execution_failures", st.execution_failures},
          {"conflicts_waited", st.conflicts},
          {"execution_sim_s", st.execution_sim_s},
          {"execution_wall_s", st.execution_wall_s},
          {"objects_rearranged", st.rearranged},
          {"top_grasps", st.top_grasps},
          {"lying_grasps", st.lying_grasps}};
}

void TmpStats::Add(const TmpStats& o) {
  depth += o.depth;
  graph_s += o.graph_s;
  search_s += o.search_s;
  motion_attempts += o.motion_attempts;
  motion_failures += o.motion_failures;
  cached_queries += o.cached_queries;
  motion_s += o.motion_s;
  executions += o.executions;
  execution_failures += o.execution_failures;
  conflicts += o.conflicts;
  execution_sim_s += o.execution_sim_s;
  execution_wall_s += o.execution_wall_s;
  rearranged += o.rearranged;
  top_grasps += o.top_grasps;
  lying_grasps += o.lying_grasps;
}

TaskRunner::TaskRunner(task::Domain domain, MotionLayer& motion, WorldPort& world,
                       TaskRunnerOptions options)
    : domain_(std::move(domain)), motion_(motion), world_(world), options_(options) {}

TaskOutcome TaskRunner::Run(const Task& task, const Progress& progress) {
  return RunTask(task, progress, Until::kDone);
}

TaskOutcome TaskRunner::PutAway(Task::Kind kind) {
  const std::string held = world_.Sense().held;
  Task task;
  task.kind = kind;
  // A clearing task's target is another robot's pick: what it holds is not that.
  if (kind == Task::Kind::kPick) task.target = held;
  if (held.empty()) {
    TaskOutcome out;
    out.success = true;
    return out;
  }
  return RunTask(task, {}, Until::kPutAway);
}

TaskOutcome TaskRunner::RunTask(const Task& task, const Progress& progress, Until until) {
  TaskOutcome out;
  TmpStats& st = out.stats;
  task::Network net(domain_);
  std::set<std::string> leave = task.leave;  // other robots' share of the blockers
  Pose X_TO = Pose::Identity();              // how the hand holds what it holds
  const std::string& self = motion_.self().id;
  const auto say = [&](const std::string& what) {
    spdlog::info("{}: {}", task.target, what);
    if (progress) progress(net.depth(), out.removed, what);
  };

  // Carries out one planned or re-planned action; returns why it failed, or "".
  enum class Step { kOk, kFailed, kStopped };
  // How the hand holds what it holds now, from the world's poses.
  const auto held_pose = [&](const WorldSnapshot& w) {
    const SceneObject* o = w.scene.FindObject(w.held);
    const auto it = w.arms.find(self);
    if (!o || it == w.arms.end()) return Pose::Identity();
    return (w.scene.FindRobot(self)->X_WB *
            motion_.model().LinkPose(it->second,
                                     motion_.model().LinkIndex(motion_.options().tool_link)))
               .inverse() *
           o->X_WO;
  };
  const auto plan = [&](const task::Action& a, const WorldSnapshot& w,
                        const std::optional<Eigen::VectorXd>& start) {
    QueryResult r;
    if (task.kind == Task::Kind::kClear && !a.args.empty() && a.args[0] == task.target) {
      // Clearing for another robot: the target is that robot's to pick.
      r.detail = fmt::format("this robot only clears for {}; another robot picks it", task.target);
      ++st.motion_failures;
      return r;
    }
    if (a.name == "pick" && !w.held.empty() && w.held == a.args[0]) {
      // Already in the hand (a later action failed after the pick): nothing to do.
      r.status = QueryStatus::kPlanned;
      r.X_TO = held_pose(w);
      r.motion.path = {start ? *start : w.arms.at(self)};
      r.motion.held_after = w.held;
      return r;
    }
    if (a.name == "pick") {
      r = motion_.PlanPick(w, a.args[0]);
    } else if (a.name == "place") {
      // A clearing task is done when its objects are off the table: they go to slots.
      r = motion_.PlanPlace(w, a.args[0], X_TO, start, task.kind == Task::Kind::kPick);
    } else {
      r = motion_.PlanHome(w, start);
    }
    if (r.cached) {
      ++st.cached_queries;
    } else {
      ++st.motion_attempts;
    }
    st.motion_s += r.planning_s;
    if (r.status != QueryStatus::kPlanned) ++st.motion_failures;
    return r;
  };
  std::string why;
  // `fresh`: plan again from the world as it is now (an action after the first of an arc:
  // its check was made from a predicted state).
  const auto execute = [&](const task::Action& a, QueryResult r, bool fresh = false) -> Step {
    if (r.motion.t.empty() && a.name == "pick") {  // nothing to move: it is in the hand
      X_TO = r.X_TO;
      return Step::kOk;
    }
    for (int attempt = 0;; ++attempt) {
      if (world_.Stopped()) return Step::kStopped;
      const WorldSnapshot w = world_.Sense();
      if (attempt > 0 || fresh || !motion_.StillValid(w, r.motion)) {
        r = plan(a, w, std::nullopt);
        if (r.status != QueryStatus::kPlanned) {
          why = fmt::format("{} {}: {}", a.name, fmt::join(a.args, " "), r.detail);
          return Step::kFailed;
        }
      }
      const auto t0 = Clock::now();
      ++st.executions;
      const auto e = world_.Execute(r.motion);
      st.execution_wall_s += SecondsSince(t0);
      st.execution_sim_s += e.sim_seconds;
      if (e.status == WorldPort::ExecStatus::kDone) {
        if (a.name == "pick") {
          X_TO = r.X_TO;
          st.top_grasps += r.family == motion::GraspFamily::kTop;
          st.lying_grasps += r.family == motion::GraspFamily::kLying;
        }
        return Step::kOk;
      }
      if (e.status == WorldPort::ExecStatus::kStopped) return Step::kStopped;
      if (e.status == WorldPort::ExecStatus::kFailed) {
        ++st.execution_failures;
        why = fmt::format("{} {}: the world refused or stopped it: {}", a.name,
                          fmt::join(a.args, " "), e.reason);
        return Step::kFailed;
      }
      ++st.conflicts;
      if (attempt >= options_.max_conflicts) {
        why = fmt::format("{} {}: another arm kept the space for {} attempts", a.name,
                          fmt::join(a.args, " "), attempt + 1);
        return Step::kFailed;
      }
    }
  };

  int dead_ends = 0;  // graphs in a row in which nothing was feasible
  // The last augment looked into and offered every object that blocks the target,
  // directly or through others: a wider one would offer nothing new.
  bool search_exhausted = false;
  std::vector<std::string> last_candidates;
  // Graphs in a row whose walk was exhausted and in which nothing was feasible.
  int exhausted_dead_ends = 0;
  // What this robot may remove now, and the graph for it.
  const auto augment = [&](const std::string& reason) {
    const auto t0 = Clock::now();
    search_exhausted = false;
    const WorldSnapshot w = world_.Sense();
    std::vector<std::string> candidates;
    const auto moves = [&](const std::string& id) {
      return std::count(out.removed.begin(), out.removed.end(), id);
    };
    if (task.kind == Task::Kind::kClear) {
      for (const auto& o : task.objects)
        if (OnTable(w, o) && moves(o) < options_.max_moves_per_object) candidates.push_back(o);
    } else if (OnTable(w, task.target)) {
      // Something the hand still holds (an action after its pick failed) goes first.
      if (!w.held.empty()) candidates.push_back(w.held);
      // Never another robot's share, nor what was moved as often as allowed. After graphs
      // in which nothing was feasible the walk looks wider: more looked into and offered.
      const ClearingWalk walk = ClearingCandidates(
          task.target, [&](const std::string& id) { return motion_.GraspBlockers(w, id).movable; },
          [&](const std::string& id) {
            return !leave.count(id) && moves(id) < options_.max_moves_per_object;
          },
          options_.max_explored * (1 + dead_ends),
          options_.max_candidates * (1 + dead_ends) - static_cast<int>(candidates.size()),
          {w.held});
      candidates.insert(candidates.end(), walk.candidates.begin(), walk.candidates.end());
      search_exhausted = walk.exhausted;
    }
    last_candidates = candidates;
    task::Bindings b = {{"target", {task.target}}, {"blocker", candidates}};
    net.Augment(b, reason);
    st.graph_s += SecondsSince(t0);
    st.depth = net.depth();
    say(fmt::format("graph {}: {}; candidates to move [{}]", net.depth(), reason,
                    fmt::join(candidates, ", ")));
  };

  const auto finish = [&](bool success, const std::string& reason) {
    out.success = success;
    out.reason = reason;
    for (std::size_t g = 0; g < net.graphs().size(); ++g) {
      std::string line = fmt::format("graph {} ({}):", g + 1, net.transitions()[g].reason);
      for (const auto& a : net.graphs()[g].arcs()) {
        if (a.name == "enter") continue;
        line += fmt::format(" {}={}", a.name, task::ArcStateName(a.state));
        if (!a.note.empty() && a.state == task::Arc::State::kInfeasible)
          line += " (" + a.note + ")";
      }
      out.trace.push_back(line);
    }
    return out;
  };

  std::string put_away;  // what the hand held at the start
  {
    // A hand that holds something (a task cut short) puts it away first.
    const WorldSnapshot w = world_.Sense();
    put_away = w.held;
    if (!w.held.empty()) {
      if (w.scene.FindObject(w.held)) {
        X_TO = held_pose(w);
        const task::Action put{"place", {w.held}};
        QueryResult r = plan(put, w, std::nullopt);
        if (r.status != QueryStatus::kPlanned || execute(put, r) != Step::kOk) {
          return finish(false, "the hand holds " + w.held + " and cannot put it away: " + why);
        }
        if (until == Until::kPutAway) say(fmt::format("put {} away", w.held));
      }
    }
  }
  if (until == Until::kPutAway) {
    const WorldSnapshot w = world_.Sense();
    const auto it = w.status.find(put_away);
    if (it != w.status.end() && it->second == ObjectStatus::kInSafeRegion)
      out.removed.push_back(put_away);
    return finish(true, "");
  }
  augment("the workspace at the start");
  // Since when the target has been in another arm's hand (the epoch: it is not).
  Clock::time_point held_elsewhere_since{};
  long helpers_left = -1;  // objects of the helpers' share still on the table
  auto helpers_moved_at = Clock::now();
  while (true) {
    if (world_.Stopped()) {
      out.stopped = true;
      return finish(false, "stopped");
    }
    if (net.succeeded()) return finish(true, "");
    if (task.kind == Task::Kind::kClear) {
      const WorldSnapshot w = world_.Sense();
      const bool clear = std::none_of(task.objects.begin(), task.objects.end(),
                                      [&](const std::string& o) { return OnTable(w, o); });
      if (clear) return finish(true, "");
    } else {
      const WorldSnapshot w = world_.Sense();
      if (!OnTable(w, task.target) && w.held != task.target) {
        // Put away while clearing for another task (this robot's or another's): in a safe
        // region is where a picked target goes.
        auto it = w.status.find(task.target);
        if (it != w.status.end() && it->second == ObjectStatus::kInSafeRegion) {
          say("already in a safe region: put there while clearing, or by another robot");
          return finish(true, "");
        }
        // In another arm's hand: an agent that held it when it was allocated here puts
        // it away (to a safe region, or back on the table).
        if (it != w.status.end() && it->second == ObjectStatus::kHeld) {
          if (held_elsewhere_since == Clock::time_point{}) {
            held_elsewhere_since = Clock::now();
            say("in another arm's hand: waiting for it to be put away");
          }
          if (SecondsSince(held_elsewhere_since) < options_.held_elsewhere_wait) {
            if (!world_.Wait(0.5)) {
              out.stopped = true;
              return finish(false, "stopped");
            }
            continue;
          }
          return finish(false, fmt::format("{} stayed in another arm's hand for {} s", task.target,
                                           options_.held_elsewhere_wait));
        }
        return finish(false, fmt::format("{} is no longer on the table", task.target));
      }
      held_elsewhere_since = {};
    }
    if (net.wants_augment()) {
      augment(fmt::format("re-arranged {}", out.removed.empty() ? "" : out.removed.back()));
      continue;
    }
    const auto t0 = Clock::now();
    const auto choice = net.Next();
    st.search_s += SecondsSince(t0);
    if (!choice) {
      // Nothing feasible here. Other robots' share of the blockers: wait for them.
      const WorldSnapshot w = world_.Sense();
      if (task.kind == Task::Kind::kPick && !leave.empty()) {
        const auto theirs = std::count_if(leave.begin(), leave.end(),
                                          [&](const std::string& o) { return OnTable(w, o); });
        if (theirs != helpers_left) {
          helpers_left = theirs;
          helpers_moved_at = Clock::now();
        }
        // Wait while the helpers make progress; when they stop, their share is this robot's.
        if (theirs > 0 && SecondsSince(helpers_moved_at) < options_.wait_for_helpers) {
          if (!world_.Wait(0.5)) continue;
          augment("waited for the other robots' share of the blockers");
          continue;
        }
        if (theirs > 0) {
          say(fmt::format("the helpers left {} of their share for {} s: this robot takes it",
                          theirs, options_.wait_for_helpers));
          leave.clear();
          augment("the helpers' share is this robot's now");
          continue;
        }
      }
      const auto notes = [&] {
        std::vector<std::string> out;
        for (const auto& a : net.graphs().back().arcs()) {
          if (a.state == task::Arc::State::kInfeasible && !a.note.empty())
            out.push_back(a.name + ": " + a.note);
        }
        return out;
      };
      // Every object that blocks the target, directly or through others, was offered and
      // none can be moved, twice, the world sensed again a second later (another arm in
      // the way may have left): no movable object would change the outcome.
      const bool exhausted = task.kind == Task::Kind::kPick && search_exhausted;
      exhausted_dead_ends = exhausted ? exhausted_dead_ends + 1 : 0;
      if (exhausted && exhausted_dead_ends == 1) {
        ++dead_ends;
        if (!world_.Wait(1.0)) continue;
        augment("no hyper-arc was feasible; the world sensed again");
        continue;
      }
      if (exhausted) {
        const std::string what =
            last_candidates.empty()
                ? fmt::format("no object on the table blocks {}", task.target)
                : fmt::format("none of the {} objects that block {}, directly or through "
                              "others, can be moved ([{}])",
                              last_candidates.size(), task.target,
                              fmt::join(last_candidates, ", "));
        return finish(false, fmt::format("no movable object would change the outcome: {}; {}",
                                         what, fmt::join(notes(), "; ")));
      }
      if (++dead_ends > options_.max_dead_ends) {
        return finish(false, fmt::format("no feasible hyper-arc in {} graphs; last: {}",
                                         net.depth(), fmt::join(notes(), "; ")));
      }
      augment("no hyper-arc was feasible");
      continue;
    }
    const task::Arc arc = net.arc(*choice);
    if (arc.actions.empty()) {
      net.MarkSolved(*choice);
      continue;
    }
    // Check every action of the hyper-arc first (each from where the previous one ends),
    // then execute them one by one.
    std::vector<QueryResult> plans;
    {
      WorldSnapshot w = world_.Sense();
      std::optional<Eigen::VectorXd> start;
      std::string fail;
      for (const auto& a : arc.actions) {
        QueryResult r = plan(a, w, start);
        if (r.status != QueryStatus::kPlanned) {
          fail = fmt::format("{} {}: {}: {}", a.name, fmt::join(a.args, " "),
                             QueryStatusName(r.status), r.detail);
          break;
        }
        if (a.name == "pick") {
          X_TO = r.X_TO;
          w.held = a.args[0];
          w.status[a.args[0]] = ObjectStatus::kHeld;
        } else if (a.name == "place") {
          w.held.clear();
          w.status[a.args[0]] = ObjectStatus::kInSafeRegion;
        }
        start = r.motion.path.back();
        w.arms[self] = *start;
        plans.push_back(std::move(r));
      }
      if (!fail.empty()) {
        net.MarkInfeasible(*choice, fail);
        say(fmt::format("{} is infeasible: {}", arc.name, fail));
        continue;
      }
    }
    say(fmt::format("carrying out {}", arc.name));
    const std::string held_before = world_.Sense().held;
    bool failed = false;
    for (std::size_t k = 0; k < arc.actions.size(); ++k) {
      const Step s = execute(arc.actions[k], std::move(plans[k]), k > 0);
      if (s == Step::kStopped) break;
      if (s == Step::kFailed) {
        failed = true;
        break;
      }
    }
    if (world_.Stopped()) continue;
    if (failed) {
      net.MarkInfeasible(*choice, why);
      say(fmt::format("{} failed: {}", arc.name, why));
      // The hand may hold what it picked: put it away before a new graph.
      const WorldSnapshot w = world_.Sense();
      if (!w.held.empty()) {
        const task::Action put{"place", {w.held}};
        QueryResult r = plan(put, w, std::nullopt);
        if (r.status != QueryStatus::kPlanned || execute(put, r) != Step::kOk) {
          return finish(false, "the hand holds " + w.held + " and cannot put it away: " + why);
        }
        if (w.held != task.target) {
          out.removed.push_back(w.held);
          ++st.rearranged;
        }
      }
      // A failure the world repeats must not deepen the network for ever.
      if (++dead_ends > options_.max_dead_ends) {
        return finish(
            false, fmt::format("{} failed {} times in a row; last: {}", arc.name, dead_ends, why));
      }
      augment("a motion failed: " + why);
      continue;
    }
    net.MarkSolved(*choice);
    // Progress is a change in the world: something set down, or a new object in the hand
    // (grasping the target it already holds again is none, so a delivery that keeps
    // failing ends in dead ends instead of looping).
    const bool placed = std::any_of(arc.actions.begin(), arc.actions.end(),
                                    [](const task::Action& a) { return a.name == "place"; });
    if (placed || world_.Sense().held != held_before) dead_ends = exhausted_dead_ends = 0;
    for (const auto& a : arc.actions) {
      if (a.name == "place" && a.args[0] != task.target) {
        out.removed.push_back(a.args[0]);
        ++st.rearranged;
      }
    }
  }
}

}  // namespace mrtmp::agents
