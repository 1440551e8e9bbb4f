// mrtmp-bench-mbm: plans every MotionBenchMaker Panda problem (MoveIt scene + request)
// with mrtmp's planner, validates every path independently at a fine step, and prints
// the table VAMP publishes: solved / valid / total and the spread of planning,
// simplification and total time, per scenario and overall.
//
//   tar xjf shared/benchmarks/mbm_panda/problems.tar.bz2 -C /tmp
//   mrtmp-bench-mbm --dataset /tmp/problems [--json FILE] [--budget S] [--limit N]
//                   [--checker fcl|simd|all]
//
// The planner checks with FCL or with the sphere checker (all: both, one after the other,
// in one run); the independent check is FCL's, unpadded, either way.
#include <filesystem>
#include <iostream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <ctime>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "bench_stats.h"
#include "mrtmp/common/logging.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/report.h"
#include "mrtmp/common/yaml_field.h"
#include "mrtmp/motion/fcl_checker.h"
#include "mrtmp/motion/planner.h"
#include "mrtmp/motion/sphere_checker.h"
#include "mrtmp/motion/trajectory.h"
#include "vamp_bridge.h"

namespace fs = std::filesystem;
using namespace mrtmp;
using namespace mrtmp::motion;

namespace {

#if defined(MRTMP_HAVE_VAMP)
bool HaveVamp() { return mrtmp_have_vamp(); }
void VampSolve(const std::vector<bench::VampObstacle>& obstacles, const bench::VampConfiguration& s,
               const bench::VampConfiguration& g, bench::VampResult& out) {
  mrtmp_vamp_solve(&obstacles, &s, &g, &out);
}
#else
bool HaveVamp() { return false; }
void VampSolve(const std::vector<bench::VampObstacle>&, const bench::VampConfiguration&,
               const bench::VampConfiguration&, bench::VampResult&) {}
#endif

struct Options {
  std::string dataset;
  std::string json;
  double budget = 1.0;
  double validate_resolution = 0.001;  // m: the independent check
  double padding = 0.001;              // half the re-check resolution: paths valid continuously
  int limit = 0;                       // problems per scenario, 0 = all
  bool require_valid = false;          // exit 1 when a solved path fails the independent check
  std::string checker = "fcl";         // fcl, simd or all
  std::string ompl_log;                // a directory for OMPL benchmark logs, one per scenario
  double overshoot = 0.005;            // m, the sphere model's bound
  double screen = SphereCheckerOptions{}.screen;  // m, the sphere checker's motion screen
  PlannerOptions planner;
};

struct Problem {
  std::string scenario;
  std::string name;
  fs::path scene, request;
};

// start and goal of a MoveIt MotionPlanRequest, by joint name.
struct Request {
  Eigen::VectorXd start, goal;
};

Request ReadRequest(const fs::path& path, const RobotModel& model) {
  const YamlField root = YamlField::Load(path.string());
  Request r;
  r.start = Eigen::VectorXd::Zero(model.num_q());
  const YamlField js = root["start_state"]["joint_state"];
  const auto names = js["name"].AsStrings();
  const auto values = js["position"].AsDoubles(static_cast<int>(names.size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    const int j = model.description().JointIndex(names[i]);
    if (j >= 0) r.start[j] = values[i];
  }
  r.goal = r.start;
  for (const auto& c : root["goal_constraints"][0]["joint_constraints"].Elements()) {
    const int j = model.description().JointIndex(c["joint_name"].AsString());
    if (j < 0) c["joint_name"].Fail("no such joint in the robot description");
    r.goal[j] = c["position"].AsDouble();
  }
  return r;
}

struct Outcome {
  std::string scenario;
  bool solved = false, valid = false, rejected = false;
  std::string why;
  double planning_us = 0, simplify_us = 0, check_us = 0;
  double duration_s = 0;  // of the time-parameterised trajectory, stopping at every waypoint
  double along_s = 0;     // through the waypoints, corners rounded within 0.05 rad
  double straight_s = 0;  // the straight line from start to goal, jerk-limited: a bound
};

class MbmBench : public Role {
 public:
  explicit MbmBench(Options o) : o_(std::move(o)) {}

  int Run(StopSignal& stop) override {
    const std::string urdf = ResolveDataUri("mrtmp://robots/panda.urdf", {}).string();
    auto model = std::make_shared<const RobotModel>(LoadRobotDescription(urdf));
    const DynamicLimits& limits = model->description().Config().limits;
    max_acceleration_ = Eigen::Map<const Eigen::VectorXd>(limits.max_acceleration.data(),
                                                          limits.max_acceleration.size());
    max_jerk_ = Eigen::Map<const Eigen::VectorXd>(limits.max_jerk.data(), limits.max_jerk.size());
    std::vector<Problem> problems;
    const std::regex scene_re("scene(\\d+)\\.yaml");
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(o_.dataset)) {
      if (e.is_directory()) dirs.push_back(e.path());
    }
    std::sort(dirs.begin(), dirs.end());
    for (const auto& dir : dirs) {
      std::vector<fs::path> scenes;
      for (const auto& e : fs::directory_iterator(dir)) {
        std::smatch m;
        const std::string name = e.path().filename().string();
        if (std::regex_match(name, m, scene_re)) scenes.push_back(e.path());
      }
      std::sort(scenes.begin(), scenes.end());
      if (o_.limit > 0 && static_cast<int>(scenes.size()) > o_.limit) scenes.resize(o_.limit);
      for (const auto& s : scenes) {
        const std::string n = s.filename().string().substr(5, 4);
        std::string scenario = dir.filename().string();
        if (scenario.size() > 6 && scenario.substr(scenario.size() - 6) == "_panda")
          scenario.resize(scenario.size() - 6);
        problems.push_back({scenario, n, s, dir / ("request" + n + ".yaml")});
      }
    }
    if (problems.empty())
      throw ConfigError(o_.dataset, "", "", "no sceneNNNN.yaml under any scenario directory");

    std::vector<std::string> checkers = {o_.checker};
    if (o_.checker == "all") checkers = {"fcl", "simd", "simd-bare"};
    if (o_.checker == "all" && HaveVamp()) checkers.push_back("vamp");
    if (o_.checker == "vamp" && !HaveVamp())
      throw ConfigError("command line", "--checker", "vamp",
                        "this build has no VAMP (configure with -DMRTMP_VAMP_DIR=...)");
    bool all_valid = true;
    nlohmann::json json;
    std::map<std::string, std::vector<Outcome>> by_checker;
    const auto started = std::chrono::system_clock::now();
    const auto t_started = std::chrono::steady_clock::now();
    std::map<std::string, double> median_total, median_planning;
    for (const auto& checker : checkers) {
      std::vector<Outcome> outcomes;
      std::map<std::string, int> rejected_why;
      for (const auto& p : problems) {
        if (stop.stop_requested()) return 128 + stop.signal_number();
        outcomes.push_back(Solve(p, model, checker));
        if (outcomes.back().rejected) ++rejected_why[outcomes.back().why];
      }
      nlohmann::json j;
      all_valid = Print(outcomes, rejected_why, checker, j) && all_valid;
      by_checker[checker] = outcomes;
      median_total[checker] = j.value("median_total_us", 0.0);
      median_planning[checker] = j.value("median_planning_us", 0.0);
      if (json.empty()) json = j;  // the first checker's at the top, as before
      json["by_checker"][checker] = j;
    }
    for (const auto& [a, b] : std::vector<std::pair<std::string, std::string>>{
             {"fcl", "simd"}, {"fcl", "simd-bare"}, {"simd", "vamp"}, {"fcl", "vamp"}}) {
      if (median_total.count(a) && median_total.count(b) && median_total[b] > 0) {
        std::cout << fmt::format("median total, {} / {}: {:.1f}; median planning: {:.1f}\n", a, b,
                                 median_total[a] / median_total[b],
                                 median_planning[a] / median_planning[b]);
      }
    }
    json["machine"] = {{"host", HostName()}, {"cores_used", 1}, {"simd", SimdIsaName(DefaultSimdIsa())}};
    if (!o_.ompl_log.empty()) {
      WriteOmplLogs(by_checker, started,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t_started).count());
    }
    if (!o_.json.empty()) WriteReport(o_.json, json);
    return o_.require_valid && !all_valid ? kExitFailure : kExitOk;
  }

 private:
  Outcome Solve(const Problem& p, const std::shared_ptr<const RobotModel>& model,
                const std::string& kind) {
    Outcome out;
    out.scenario = p.scenario;
    SceneLoadOptions exact;
    exact.moveit_support_tolerance = -1;  // the collision world as it is
    const std::string text = ReadFile(p.scene);
    const Scene scene = ParseScene(text, p.scene.string(), p.scene.parent_path(), exact);
    AllowedCollisions acm;
    for (const auto& [a, b] : MoveItAllowedCollisions(text, p.scene.string()))
      acm.Allow(*model, a, b);
    const Request req = ReadRequest(p.request, *model);
    // Fingers at the request's opening (wider than the real hand's travel): collision
    // geometry only, limits checked on the arm joints below.
    for (const auto* q : {&req.start, &req.goal}) {
      for (int j = 0; j < 7; ++j) {
        if ((*q)[j] < model->lower()[j] - 1e-9 || (*q)[j] > model->upper()[j] + 1e-9) {
          out.rejected = true;
          out.why = fmt::format("{} beyond the limit of {}", q == &req.start ? "start" : "goal",
                                model->description().joints[j].name);
          return out;
        }
      }
    }
    const auto obstacles = SceneObstacles(scene);
    FclCheckerOptions padded;
    padded.padding = o_.padding;
    // The independent judge: unpadded FCL, its own instance.
    FclChecker judge(model, scene.robots[0].X_WB, obstacles, FclCheckerOptions{}, &acm);
    judge.set_check_limits(false);
    if (kind == "vamp") {
      // VAMP's own Panda (its spheres, its fingers), its RRT-Connect and simplification,
      // the obstacles in the robot's base frame; the path judged as ours are.
      std::vector<bench::VampObstacle> in_base;
      for (const auto& o : obstacles) {
        const Pose X_BO = scene.robots[0].X_WB.inverse() * o.X_WO;
        const Eigen::Quaterniond r(X_BO.linear());
        bench::VampObstacle v;
        v.box = o.shape.kind == Shape::Kind::kBox;
        for (int k = 0; k < 3; ++k) {
          v.centre[k] = static_cast<float>(X_BO.translation()[k]);
          v.size[k] = static_cast<float>(o.shape.box_size[k]);
        }
        v.quaternion_xyzw = {float(r.x()), float(r.y()), float(r.z()), float(r.w())};
        v.radius = static_cast<float>(o.shape.radius);
        v.length = static_cast<float>(o.shape.length);
        in_base.push_back(v);
      }
      bench::VampConfiguration s{}, g{};
      for (int k = 0; k < 7; ++k) {
        s[k] = req.start[k];
        g[k] = req.goal[k];
      }
      bench::VampResult v;
      VampSolve(in_base, s, g, v);
      if (!v.start_valid || !v.goal_valid) {
        out.rejected = true;
        out.why = !v.start_valid ? "start invalid for VAMP" : "goal invalid for VAMP";
        return out;
      }
      out.solved = v.solved;
      out.planning_us = v.planning_us;
      out.simplify_us = v.simplify_us;
      if (!out.solved) return out;
      std::vector<Eigen::VectorXd> path;
      for (const auto& q7 : v.path) {
        Eigen::VectorXd q = req.start;
        for (int k = 0; k < 7; ++k) q[k] = q7[k];
        path.push_back(q);
      }
      path.front() = req.start;
      path.back() = req.goal;
      out.valid = true;
      for (std::size_t i = 0; i + 1 < path.size() && out.valid; ++i)
        out.valid = judge.IsMotionValidWithin(path[i], path[i + 1], o_.validate_resolution);
      Time(path, *model, out);
      return out;
    }
    std::unique_ptr<CollisionChecker> checker;
    if (kind == "simd" || kind == "simd-bare") {
      SphereCheckerOptions so;
      so.padding = o_.padding;
      so.max_overshoot = o_.overshoot;
      so.screen = o_.screen;
      so.exact_near_contact = kind == "simd";
      auto spheres = std::make_unique<SphereChecker>(model, scene.robots[0].X_WB, obstacles, so,
                                                     &acm, SphereModelFor(*model));
      spheres->set_check_limits(false);
      checker = std::move(spheres);
    } else {
      auto fcl = std::make_unique<FclChecker>(model, scene.robots[0].X_WB, obstacles, padded, &acm);
      fcl->set_check_limits(false);
      checker = std::move(fcl);
    }
    MotionPlanner planner(model, std::move(checker), "panda_hand_tcp", o_.planner);
    const PlanResult r = planner.Plan({req.start, req.goal, std::nullopt, o_.budget});
    if (r.status == PlanStatus::kStartInvalid || r.status == PlanStatus::kGoalInvalid) {
      out.rejected = true;
      out.why =
          fmt::format("{} ({})", PlanStatusName(r.status), r.detail.substr(0, r.detail.find(':')));
      spdlog::info("{} {}: {}: {}", p.scenario, p.name, PlanStatusName(r.status), r.detail);
      return out;
    }
    out.solved = r.status == PlanStatus::kSolved;
    out.planning_us = r.planning_s * 1e6;
    out.simplify_us = r.simplify_s * 1e6;
    out.check_us = r.check_s * 1e6;
    if (!out.solved) {
      spdlog::info("{} {}: {}: {}", p.scenario, p.name, PlanStatusName(r.status), r.detail);
      return out;
    }
    out.valid = true;
    for (std::size_t i = 0; i + 1 < r.path.size() && out.valid; ++i) {
      out.valid = judge.IsMotionValidWithin(r.path[i], r.path[i + 1], o_.validate_resolution);
    }
    if (!out.valid) {
      spdlog::warn("{} {}: the path fails the independent check at {} m", p.scenario, p.name,
                   o_.validate_resolution);
    }
    Time(r.path, *model, out);
    return out;
  }

  // Times a path at the Panda's full velocity, acceleration and jerk limits: stopping at
  // every waypoint, and through them.
  void Time(const std::vector<Eigen::VectorXd>& path, const RobotModel& model, Outcome& out) const {
    out.duration_s =
        TimeParameterize(path, model.velocity(), max_acceleration_, 0.01, max_jerk_).duration();
    out.along_s = TimeParameterizeAlongPath(path, model.velocity(), max_acceleration_, 0.05, 0.01,
                                            1e-3, max_jerk_)
                      .duration();
    out.straight_s = TimeParameterize({path.front(), path.back()}, model.velocity(),
                                      max_acceleration_, 0.01, max_jerk_)
                         .duration();
  }

  // Prints the tables; returns whether every solved path passed the independent check.
  // One log per scenario in the format of OMPL's Benchmark class, which
  // ompl_benchmark_statistics.py turns into the database Planner Arena reads: an
  // experiment per scenario, a "planner" per checker, a run per problem.
  void WriteOmplLogs(const std::map<std::string, std::vector<Outcome>>& by_checker,
                     std::chrono::system_clock::time_point started, double seconds) const {
    std::filesystem::create_directories(o_.ompl_log);
    std::set<std::string> scenarios;
    for (const auto& [checker, outcomes] : by_checker)
      for (const auto& o : outcomes) scenarios.insert(o.scenario);
    const std::time_t t = std::chrono::system_clock::to_time_t(started);
    char date[64];
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S", std::gmtime(&t));
    for (const auto& scenario : scenarios) {
      std::ostringstream out;
      std::size_t runs = 0;
      for (const auto& o : by_checker.begin()->second) runs += o.scenario == scenario;
      out << "mrtmp version " << MRTMP_VERSION << "\n";
      out << "Experiment mbm_" << scenario << "\n";
      out << "0 experiment properties\n";
      out << "Running on " << HostName() << "\n";
      out << "Starting at " << date << "\n";
      out << "<<<|\n"
          << fmt::format("MotionBenchMaker {} (Panda); padding {} m, re-check {} m, judged by "
                         "unpadded FCL at {} m; planner {}\n",
                         scenario, o_.padding, o_.planner.check_resolution,
                         o_.validate_resolution, o_.planner.planner)
          << "|>>>\n";
      out << "<<<|\none core; SIMD " << SimdIsaName(DefaultSimdIsa()) << "\n|>>>\n";
      out << o_.planner.seed << " is the random seed\n";
      out << o_.budget << " seconds per run\n";
      out << "0 MB per run\n";
      out << runs << " runs per planner\n";
      out << seconds << " seconds spent to collect the data\n";
      out << "0 enum types\n";
      out << by_checker.size() << " planners\n";
      for (const auto& [checker, outcomes] : by_checker) {
        out << (checker == "vamp" ? std::string("vamp_rrtc") : fmt::format("mrtmp_{}_{}", o_.planner.planner, checker)) << "\n";
        out << "0 common properties\n";
        // In the order of OMPL's own: sorted by name.
        out << "7 properties for each run\n"
            << "rejected BOOLEAN\nsimplification_time REAL\nsolved BOOLEAN\ntime REAL\n"
            << "trajectory_duration REAL\nvalid BOOLEAN\nverification_time REAL\n";
        out << runs << " runs\n";
        for (const auto& o : outcomes) {
          if (o.scenario != scenario) continue;
          out << fmt::format("{}; {}; {}; {}; {}; {}; {}; \n", int(o.rejected), o.simplify_us * 1e-6,
                             int(o.solved), o.planning_us * 1e-6, o.duration_s, int(o.valid),
                             o.check_us * 1e-6);
        }
        out << ".\n";
      }
      const std::string path = (fs::path(o_.ompl_log) / ("mbm_" + scenario + ".log")).string();
      WriteFileAtomically(path, out.str());
    }
    std::cout << fmt::format("OMPL benchmark logs: {}/mbm_*.log (ompl_benchmark_statistics.py "
                             "makes the Planner Arena database)\n",
                             o_.ompl_log);
  }

  // The robot's spheres, made once.
  std::shared_ptr<const SphereModel> SphereModelFor(const RobotModel& model) {
    if (!spheres_) spheres_ = std::make_shared<const SphereModel>(model, o_.overshoot);
    return spheres_;
  }

  bool Print(const std::vector<Outcome>& outcomes, const std::map<std::string, int>& rejected_why,
             const std::string& checker, nlohmann::json& json) const {
    std::map<std::string, std::vector<const Outcome*>> by;
    for (const auto& o : outcomes) {
      by[o.scenario].push_back(&o);
      by["all"].push_back(&o);
    }
    std::cout << fmt::format(
        "mrtmp-bench-mbm: {} problems, checker {}, planner {}, budget {} s, padding {} m, planning "
        "resolution {} m, re-check {} m, independent check {} m (unpadded FCL)\n",
        outcomes.size(),
        checker == "simd"   ? fmt::format("spheres ({}, overshoot {} m; FCL decides within the overshoot of contact)", SimdIsaName(DefaultSimdIsa()), o_.overshoot)
        : checker == "simd-bare" ? fmt::format("spheres alone ({}, overshoot {} m)", SimdIsaName(DefaultSimdIsa()), o_.overshoot)
        : checker == "vamp" ? std::string("VAMP (its Panda, RRT-Connect and simplification; total = planning + simplification)")
                            : std::string("fcl"),
        o_.planner.planner, o_.budget, o_.padding, o_.planner.planning_resolution,
        o_.planner.check_resolution, o_.validate_resolution);
    std::cout << fmt::format(
        "times in us over solved problems: min / 25 % / median / 75 % / 95 % / max\n\n");
    for (const auto& [name, list] : by) {
      int solved = 0, valid = 0, rejected = 0;
      std::vector<double> plan, simp, check, total, duration, along, straight;
      for (const auto* o : list) {
        rejected += o->rejected;
        if (!o->solved) continue;
        ++solved;
        valid += o->valid;
        plan.push_back(o->planning_us);
        simp.push_back(o->simplify_us);
        check.push_back(o->check_us);
        total.push_back(o->planning_us + o->simplify_us + o->check_us);
        duration.push_back(o->duration_s);
        along.push_back(o->along_s);
        straight.push_back(o->straight_s);
      }
      const bench::Stats sp = bench::Summarise(plan), ss = bench::Summarise(simp),
                         sc = bench::Summarise(check), st = bench::Summarise(total);
      std::cout << fmt::format("{:<18} solved/valid/total {}/{}/{}  (rejected {})\n", name, solved,
                               valid, list.size(), rejected);
      double planning_sum_s = 0;
      for (double us : plan) planning_sum_s += us * 1e-6;
      std::cout << fmt::format("  planning       {}   (sum {:.2f} s)\n", bench::Row(sp), planning_sum_s);
      std::cout << fmt::format("  simplification {}\n", bench::Row(ss));
      std::cout << fmt::format("  re-check       {}\n", bench::Row(sc));
      std::cout << fmt::format("  total          {}\n", bench::Row(st));
      std::cout << fmt::format(
          "  trajectory median {:.2f} s stopping at every waypoint, {:.2f} s through them "
          "(corners rounded within 0.05 rad), jerk-limited, at the Panda's full limits; the "
          "straight line from start to goal (colliding or not) {:.2f} s\n\n",
          bench::Summarise(duration).median, bench::Summarise(along).median,
          bench::Summarise(straight).median);
      nlohmann::json j = {{"solved", solved},
                          {"valid", valid},
                          {"total", list.size()},
                          {"rejected", rejected},
                          {"median_planning_us", sp.median},
                          {"median_total_us", st.median},
                          {"planning_sum_s", planning_sum_s},
                          {"planning_us", bench::ToJson(sp)},
                          {"simplification_us", bench::ToJson(ss)},
                          {"recheck_us", bench::ToJson(sc)},
                          {"total_us", bench::ToJson(st)},
                          {"trajectory_s", bench::ToJson(bench::Summarise(duration))},
                          {"trajectory_through_s", bench::ToJson(bench::Summarise(along))},
                          {"trajectory_straight_line_s", bench::ToJson(bench::Summarise(straight))}};
      if (name == "all") {
        for (auto& [k, v] : j.items()) json[k] = v;
      } else {
        json["scenarios"][name] = j;
      }
    }
    std::cout << "rejected start/goal states:\n";
    for (const auto& [why, n] : rejected_why) std::cout << fmt::format("  {:>4}  {}\n", n, why);
    json["rejected_why"] = rejected_why;
    json["checker"] = checker;
    return json["valid"] == json["solved"];
  }

  Options o_;
  Eigen::VectorXd max_acceleration_, max_jerk_;
  std::shared_ptr<const SphereModel> spheres_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  return RunProcess(
      argc, argv,
      {"mrtmp-bench-mbm", "bench", "MotionBenchMaker Panda problems with mrtmp's planner"},
      [&](CLI::App& app, CommonOptions&) {
        app.add_option("--dataset", o.dataset, "the extracted problems/ directory")
            ->required()
            ->check(CLI::ExistingDirectory);
        app.add_option("--json", o.json, "write the results here");
        app.add_option("--budget", o.budget, "seconds of planning per problem")
            ->capture_default_str();
        app.add_option("--limit", o.limit, "problems per scenario (0: all)")->capture_default_str();
        app.add_option("--planner", o.planner.planner, "OMPL planner")->capture_default_str();
        app.add_option("--planning-resolution", o.planner.planning_resolution,
                       "m any robot point may move between states checked while planning")
            ->capture_default_str();
        app.add_option("--check-resolution", o.planner.check_resolution,
                       "m, the planner's own re-check")
            ->capture_default_str();
        app.add_option("--validate-resolution", o.validate_resolution,
                       "m, the independent (unpadded) check")
            ->capture_default_str();
        app.add_option("--padding", o.padding, "m around the robot while planning")
            ->capture_default_str();
        app.add_option("--seed", o.planner.seed, "planner seed")->capture_default_str();
        app.add_option("--checker", o.checker,
                       "fcl, simd (the sphere checker; FCL decides within the spheres' overshoot of "
                       "contact), simd-bare (the spheres alone), vamp (VAMP itself, when built with "
                       "it) or all (each in turn, in one run)")
            ->check(CLI::IsMember({"fcl", "simd", "simd-bare", "vamp", "all"}))
            ->capture_default_str();
        app.add_option("--ompl-log", o.ompl_log,
                       "write OMPL benchmark logs here, one per scenario, for "
                       "ompl_benchmark_statistics.py and Planner Arena");
        app.add_option("--overshoot", o.overshoot,
                       "m the sphere checker's spheres may reach beyond the robot's geometry")
            ->capture_default_str();
        app.add_option("--screen", o.screen,
                       "m the sphere checker grows its spheres by to screen a motion at states "
                       "farther apart (SphereCheckerOptions::screen; 0: off)")
            ->check(CLI::Range(0.0, 0.05))
            ->capture_default_str();
        app.add_flag("--require-valid", o.require_valid,
                     "exit 1 when a solved path fails the independent check");
      },
      [&](const CommonOptions&) { return std::make_unique<MbmBench>(o); });
}
