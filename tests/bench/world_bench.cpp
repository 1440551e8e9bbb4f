// mrtmp-bench-world: how fast the world simulates, in simulated seconds per wall second
// on one core, for 6 to 64 objects while two Pandas move:
//   above   - both arms cycle between poses above the clutter;
//   pick    - each arm in turn grasps an object in front of it from above (where its
//             fingers have the most room), lifts it 10 cm and sets it back down;
//   through - both hands sweep through the clutter 8 cm above the table, pushing objects.
// Each run is cut into 1 s windows of simulated time; the table quotes the median and the
// slowest window, and the whole run. Writes JSON with --json.
#include <chrono>
#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "bench_stats.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/report.h"
#include "mrtmp/common/scene_generator.h"
#include "mrtmp/motion/ik.h"
#include "mrtmp/world/simulation.h"

using namespace mrtmp;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  std::string json;
  std::vector<int> objects = {6, 16, 32, 64};
  double seconds = 20;
  std::vector<std::string> scenarios = {"above", "pick", "through"};
  int cells = 0;  // > 0: that many work cells of two Pandas, `objects` on each table
  world::SimulationOptions simulation;
};

// Tool pointing down, its fingers closing along the world direction at `yaw` + pi/2.
Pose TopDown(const Eigen::Vector3d& p, double yaw = 0) {
  return MakePose(p, M_PI, 0, 0) * MakePose({0, 0, 0}, 0, 0, -yaw);
}

// One step of a bench motion: a tool pose to reach in a straight line, or a gripper action.
struct Item {
  std::optional<Pose> pose;
  std::optional<world::GripperStep> gripper;
};

// A command through tool poses: straight lines sampled every 2 cm and solved by IK, timed
// at a third of each joint's velocity limit.
std::optional<world::ArmCommand> Through(const motion::IkSolver& ik, const RobotModel& model,
                                         const std::string& robot, const Pose& X_WB,
                                         const std::vector<double>& joints,
                                         const std::vector<Item>& items, std::uint64_t request) {
  world::ArmCommand c;
  c.robot_id = robot;
  c.epoch = 1;
  c.request_id = request;
  for (int j = 0; j < 7; ++j) c.joint_names.push_back(model.description().joints[j].name);
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(joints.data(), model.num_q());
  double t = 0;
  c.waypoints.push_back({0, q.head(7), {}, {}});
  Pose from = X_WB * model.LinkPose(q, ik.tip());
  for (const Item& item : items) {
    if (item.gripper) {
      world::GripperStep g = *item.gripper;
      g.time = t;
      c.gripper.push_back(g);
      t += 0.25;  // rest while the fingers move
      c.waypoints.push_back({t, q.head(7), {}, {}});
      continue;
    }
    const Pose& to = *item.pose;
    const Eigen::Vector3d a = from.translation(), b = to.translation();
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.02)));
    for (int i = 1; i <= n; ++i) {
      const Eigen::Quaterniond qa(from.linear()), qb(to.linear());
      const Pose X = MakePose(a + (b - a) * (double(i) / n), qa.slerp(double(i) / n, qb));
      const auto r = ik.Solve(X_WB.inverse() * X, q);
      if (r.status != motion::IkStatus::kSolved) return std::nullopt;
      double dt = 0.02;
      for (int j = 0; j < 7; ++j)
        dt = std::max(dt, std::abs(r.q[j] - q[j]) / (model.velocity()[j] / 3));
      t += dt;
      q = r.q;
      c.waypoints.push_back({t, q.head(7), {}, {}});
    }
    from = to;
  }
  return c;
}

class WorldBench : public Role {
 public:
  explicit WorldBench(Options o) : o_(std::move(o)) {}

  int Run(StopSignal& stop) override {
    nlohmann::json json = nlohmann::json::array();
    std::cout << "world simulation speed, simulated s per wall s (one core), " << o_.seconds
              << " s simulated per run, "
              << (o_.cells > 0 ? fmt::format("{} work cells of two Pandas, all moving", o_.cells)
                               : std::string("two Pandas moving"))
              << "\n";
    std::cout << fmt::format(
        "{:>8} {:>9} {:>8} {:>8} {:>8} {:>8} {:>9} {:>8} {:>8} {:>8} {:>8} {:>9} {:>9} {:>8} "
        "{:>9}\n",
        "objects", "scenario", "median", "slowest", "whole", "awake~", "rebuilds", "steps", "polls",
        "physics", "rebuild", "contacts", "moved>1cm", "aborted", "idle arms");
    for (const std::string& scenario : o_.scenarios) {
      for (int n : o_.objects) {
        if (stop.stop_requested()) return 130;
        json.push_back(RunOne(scenario, n));
      }
    }
    if (!o_.json.empty()) WriteReport(o_.json, json);
    return 0;
  }

 private:
  nlohmann::json RunOne(const std::string& scenario, int n) {
    ClutterOptions c;
    c.objects = n;
    c.seed = 7;
    c.clutter = n > 32 ? 1.0 : 0.5;
    c.cells = o_.cells;
    const Scene scene = GenerateClutterScene(c);
    world::WorldState state(scene);
    world::Simulation sim(state, o_.simulation);
    auto model = std::make_shared<const RobotModel>(state.descriptions()[0]);
    const motion::IkSolver ik(model, "panda_hand_tcp");
    const double z = scene.tables[0].X_WT.translation().z() + (scenario == "above" ? 0.25 : 0.08);
    // Each arm's own side of the table: a loop in front of its base.
    std::vector<std::vector<Item>> loops;
    for (const auto& r : scene.robots) {
      const Eigen::Vector3d base = r.X_WB.translation();
      const Eigen::Vector3d ahead = r.X_WB.linear().col(0);
      const Eigen::Vector3d side = r.X_WB.linear().col(1);
      std::vector<Item> loop;
      for (const auto& [f, s] : std::vector<std::pair<double, double>>{
               {0.35, -0.25}, {0.5, -0.25}, {0.5, 0.25}, {0.35, 0.25}}) {
        Eigen::Vector3d p = base + f * ahead + s * side;
        p.z() = z;
        loop.push_back({TopDown(p), std::nullopt});
      }
      loops.push_back(loop);
    }
    std::vector<std::uint64_t> next_request(scene.robots.size(), 1);
    std::vector<bool> busy(scene.robots.size(), false);
    int parked = 0;
    const auto picks = PickOrder(scene);
    std::vector<std::size_t> next_pick(scene.robots.size(), 0);
    const auto submit = [&](std::size_t a) {
      const auto& rr = state.robots()[a];
      std::vector<Item> items = loops[a];
      if (scenario == "pick") {
        const auto& list = picks[a];
        if (list.empty()) throw std::runtime_error("no object for " + rr.robot.id + " to pick");
        items = PickAndPutBack(state, list[next_pick[a]++ % list.size()]);
      }
      auto cmd =
          Through(ik, *model, rr.robot.id, rr.robot.X_WB, rr.joints, items, next_request[a]++);
      if (!cmd) {
        // An arm whose loop or pick has no IK solution sits the run out (only in cells the
        // generator packs tighter than the bench's fixed loops expect).
        spdlog::warn("IK failed for the bench's motion of {}: it sits the run out", rr.robot.id);
        ++parked;
        busy[a] = true;
        return;
      }
      if (auto rejected = sim.Submit(*cmd))
        throw std::runtime_error("bench command rejected: " + rejected->reason);
      busy[a] = true;
    };
    // Settle first (not timed): the objects come to rest and sleep.
    world::SimEvents events;
    sim.AdvanceTo(2.0, events);
    std::vector<double> window_speed;
    std::size_t contacts = 0;
    int failed = 0;
    std::vector<double> awake;
    const double physics0 = sim.stats().physics_seconds, rebuild0 = sim.stats().rebuild_seconds;
    const long steps0 = sim.stats().integration_steps, rebuilds0 = sim.stats().rebuilds,
               polls0 = sim.stats().polls;
    const auto start = Clock::now();
    auto window_start = start;
    double next_window = sim.time() + 1;
    const double end = sim.time() + o_.seconds;
    while (sim.time() < end - 1e-9) {
      for (std::size_t a = 0; a < busy.size(); ++a) {
        if (!busy[a]) submit(a);
      }
      events.Clear();
      sim.AdvanceTo(std::min(end, sim.time() + 1.0 / 30), events);
      for (const auto& r : events.results) {
        busy[static_cast<std::size_t>(state.RobotIndex(r.robot_id))] = false;
        if (r.status != world::ExecStatus::kDone) ++failed;
      }
      contacts += events.contacts.size();
      awake.push_back(sim.stats().awake_objects);
      if (sim.time() >= next_window - 1e-9) {
        const auto now = Clock::now();
        window_speed.push_back(1.0 / std::chrono::duration<double>(now - window_start).count());
        window_start = now;
        next_window += 1;
      }
    }
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    int moved = 0;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      moved += (state.objects()[i].object.X_WO.translation() - scene.objects[i].X_WO.translation())
                   .norm() > 0.01;
    }
    const auto s = bench::Summarise(window_speed);
    const long steps = sim.stats().integration_steps - steps0,
               rebuilds = sim.stats().rebuilds - rebuilds0;
    const long polls = sim.stats().polls - polls0;
    const double physics_share = (sim.stats().physics_seconds - physics0) / wall;
    const double rebuild_share = (sim.stats().rebuild_seconds - rebuild0) / wall;
    std::cout << fmt::format(
        "{:>8} {:>9} {:>7.1f}x {:>7.1f}x {:>7.1f}x {:>8} {:>9} {:>8} {:>8} {:>7.0f}% {:>7.0f}% "
        "{:>9} {:>9} {:>8} {:>9}\n",
        n, scenario, s.median, s.min, o_.seconds / wall, bench::Quantile(awake, 0.5), rebuilds,
        steps, polls, 100 * physics_share, 100 * rebuild_share, contacts, moved, failed, parked);
    return {{"objects", n},
            {"scenario", scenario},
            {"simulated_s", o_.seconds},
            {"wall_s", wall},
            {"speed_median", s.median},
            {"speed_slowest_window", s.min},
            {"speed_whole", o_.seconds / wall},
            {"awake_median", bench::Quantile(awake, 0.5)},
            {"awake_max", bench::Quantile(awake, 1.0)},
            {"rebuilds", rebuilds},
            {"integration_steps", steps},
            {"polls", polls},
            {"physics_share", physics_share},
            {"rebuild_share", rebuild_share},
            {"collision_events", contacts},
            {"objects_moved", moved},
            {"aborted_commands", failed},
            {"cells", o_.cells},
            {"arms", scene.robots.size()},
            {"arms_sitting_out", parked}};
  }

  // For each robot, the objects it picks in turn: the ones well in front of it.
  static std::vector<std::vector<int>> PickOrder(const Scene& scene) {
    std::vector<std::vector<int>> out;
    for (const auto& r : scene.robots) {
      std::vector<int> list;
      for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Eigen::Vector3d d = r.X_WB.inverse() * scene.objects[i].X_WO.translation();
        if (d.x() > 0.3 && d.x() < 0.6 && std::abs(d.y()) < 0.3)
          list.push_back(static_cast<int>(i));
      }
      // A sparse table may leave that band empty: then the nearest object in front.
      if (list.empty()) {
        double best = 1e9;
        for (std::size_t i = 0; i < scene.objects.size(); ++i) {
          const Eigen::Vector3d d = r.X_WB.inverse() * scene.objects[i].X_WO.translation();
          if (d.x() > 0.3 && d.head<2>().norm() < best)
            best = d.head<2>().norm(), list = {static_cast<int>(i)};
        }
      }
      out.push_back(list);
    }
    return out;
  }

  // A top grasp of object i where the fingers have the most room, a 10 cm lift, and the
  // object set back down where it was.
  static std::vector<Item> PickAndPutBack(const world::WorldState& state, int i) {
    const world::ObjectRecord& r = state.objects()[i];
    const Eigen::Vector3d c = r.object.X_WO.translation();
    const double top = HighestPoint(r.object.shape, r.object.X_WO);
    double best_yaw = 0, best_room = -1e9;
    for (int k = 0; k < 8; ++k) {
      const double yaw = Yaw(r.object.X_WO) + k * M_PI / 8;
      const Eigen::Vector3d u(-std::sin(yaw), std::cos(yaw), 0);  // closing direction
      double room = 1e9;
      for (const auto& o : state.objects()) {
        if (o.object.id == r.object.id) continue;
        for (double side : {-1.0, 1.0}) {
          const Eigen::Vector3d finger = c + side * 0.055 * u;
          room = std::min(room, (o.object.X_WO.translation() - finger).head<2>().norm());
        }
      }
      if (room > best_room) best_room = room, best_yaw = yaw;
    }
    const Eigen::Vector3d grasp(c.x(), c.y(), top - 0.015);
    const Eigen::Vector3d above = grasp + Eigen::Vector3d(0, 0, 0.1);
    return {{TopDown(above, best_yaw), std::nullopt},
            {TopDown(grasp, best_yaw), std::nullopt},
            {std::nullopt, world::GripperStep{0, true, 0.0, r.object.id}},
            {TopDown(above, best_yaw), std::nullopt},
            {TopDown(grasp + Eigen::Vector3d(0, 0, 0.003), best_yaw), std::nullopt},
            {std::nullopt, world::GripperStep{0, false, 0.08, ""}},
            {TopDown(above, best_yaw), std::nullopt}};
  }

  Options o_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  return RunProcess(
      argc, argv,
      {"mrtmp-bench-world", "bench", "simulation speed of the world with two arms moving"},
      [&](CLI::App& app, CommonOptions&) {
        app.add_option("--json", o.json, "write the results here");
        app.add_option("--objects", o.objects, "object counts (comma-separated)")
            ->delimiter(',')
            ->capture_default_str();
        app.add_option("--seconds", o.seconds, "simulated seconds per run")
            ->check(CLI::Range(1.0, 3600.0))
            ->capture_default_str();
        app.add_option("--accuracy", o.simulation.accuracy, "integrator accuracy")
            ->capture_default_str();
        app.add_option("--stiffness", o.simulation.stiffness, "contact stiffness")
            ->capture_default_str();
        app.add_flag("!--no-sleep", o.simulation.sleeping, "keep every object in the dynamics");
        app.add_option("--sleep-after", o.simulation.sleep_after,
                       "s at rest before an object sleeps")
            ->capture_default_str();
        app.add_option("--wake-margin", o.simulation.wake_margin,
                       "m of clearance that wakes an object")
            ->capture_default_str();
        app.add_option("--poll", o.simulation.max_poll_interval, "s between polls of the physics")
            ->capture_default_str();
        app.add_option("--cells", o.cells,
                       "K > 0: K work cells of two Pandas each, with --objects on every table")
            ->check(CLI::Range(0, 64))
            ->capture_default_str();
        app.add_flag("!--one-system", o.simulation.shard_cells,
                     "simulate every cell in one Simbody system (default: each cell on its own)");
        app.add_option("--scenario", o.scenarios, "above, pick, through")
            ->delimiter(',')
            ->check(CLI::IsMember({"above", "pick", "through"}))
            ->capture_default_str();
      },
      [&](const CommonOptions&) { return std::make_unique<WorldBench>(o); });
}
