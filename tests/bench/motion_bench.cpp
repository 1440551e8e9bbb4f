// mrtmp-bench-motion: the motion layer's costs on this machine, one core.
//   1. collision checks per second: one Panda at its table with 6, 20 and 64 objects,
//      random states within the limits and free states (no early exit), for each checker:
//      FCL, the sphere checker one state at a time, and its batches in SIMD lanes;
//   2. the sphere checker against FCL on random states: free for the spheres but not for
//      the exact geometry (must be 0), and in contact for the spheres but free for the
//      geometry grown by their overshoot (must be 0);
//   3. IK for side grasps over random table positions: success rate and solve time.
// Prints tables (medians and percentiles of repeated batches) and writes JSON.
#include <chrono>
#include <iostream>
#include <set>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "bench_stats.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/report.h"
#include "mrtmp/common/scene_generator.h"
#include "mrtmp/motion/fcl_checker.h"
#include "mrtmp/motion/grasp.h"
#include "mrtmp/motion/ik.h"
#include "mrtmp/motion/sphere_checker.h"

using namespace mrtmp;
using namespace mrtmp::motion;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  std::string json;
  int batches = 9;
  int batch_size = 2000;
  int ik_targets = 300;
  std::string checker = "all";  // fcl, simd or all
  int agreement = 100000;       // random states per scene for the agreement counts
  bool require_agreement = false;  // exit 1 on any disagreement
};

class MotionBench : public Role {
 public:
  explicit MotionBench(Options o) : o_(o) {}

  int Run(StopSignal&) override {
    auto model = std::make_shared<const RobotModel>(
        LoadRobotDescription(ResolveDataUri("mrtmp://robots/panda.urdf", {}).string()));
    nlohmann::json json;
    const SimdIsa isa = DefaultSimdIsa();
    const auto sphere_model = std::make_shared<const SphereModel>(*model, 0.005);
    std::cout << fmt::format("sphere model: {}\n", sphere_model->Report(*model));
    std::cout << fmt::format(
        "collision checks per second, one core (one Panda at the table; random: states within "
        "the limits; free: random states free for FCL, no early exit); SIMD: {} ({} lanes)\n",
        SimdIsaName(isa), SimdLanes(isa));
    std::cout << fmt::format("{:>8} {:<16} {:>13} {:>13} {:>9} {:>13} {:>9}\n", "objects",
                             "checker", "random med/s", "free med/s", "x fcl", "min/s", "valid");
    const bool fcl = o_.checker != "simd", simd = o_.checker != "fcl";
    for (int n : {6, 20, 64}) {
      ClutterOptions c;
      c.objects = n;
      c.seed = 3;
      const Scene scene = GenerateClutterScene(c);
      const Pose X_WB = scene.robots[0].X_WB;
      const auto obstacles = SceneObstacles(scene);
      const FclChecker exact(model, X_WB, obstacles);
      SphereCheckerOptions so;
      so.isa = isa;
      // FCL decides the states within the spheres' overshoot of contact (the default), and
      // the spheres alone.
      const SphereChecker spheres(model, X_WB, obstacles, so, nullptr, sphere_model);
      so.exact_near_contact = false;
      const SphereChecker bare(model, X_WB, obstacles, so, nullptr, sphere_model);
      SeededRandom rng(5);
      const auto random_state = [&] {
        Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(scene.robots[0].initial_joints.data(),
                                                              model->num_q());
        for (int i = 0; i < 7; ++i) q[i] = rng.Uniform(model->lower()[i], model->upper()[i]);
        return q;
      };
      std::vector<std::vector<Eigen::VectorXd>> random(o_.batches), free(o_.batches);
      for (int b = 0; b < o_.batches; ++b) {
        while (static_cast<int>(random[b].size()) < o_.batch_size) random[b].push_back(random_state());
        while (static_cast<int>(free[b].size()) < o_.batch_size) {
          Eigen::VectorXd q = random_state();
          if (exact.IsStateValid(q)) free[b].push_back(q);
        }
      }
      nlohmann::json& jn = json["collision_checks_per_s"][std::to_string(n)];
      double fcl_random = 0, fcl_free = 0;
      const auto measure = [&](const std::string& name, const auto& check_all) {
        bench::Stats st[2];
        int valid = 0, total = 0;
        for (int kind = 0; kind < 2; ++kind) {
          std::vector<double> rates;
          for (int b = 0; b < o_.batches; ++b) {
            const auto& states = kind == 0 ? random[b] : free[b];
            const auto t0 = Clock::now();
            const int v = check_all(states);
            rates.push_back(states.size() / std::chrono::duration<double>(Clock::now() - t0).count());
            if (kind == 0) {
              valid += v;
              total += static_cast<int>(states.size());
            }
          }
          st[kind] = bench::Summarise(rates);
        }
        if (name == "fcl") {
          fcl_random = st[0].median;
          fcl_free = st[1].median;
        }
        std::cout << fmt::format("{:>8} {:<16} {:>13.0f} {:>13.0f} {:>9} {:>13.0f} {:>8.0f}%\n", n,
                                 name, st[0].median, st[1].median,
                                 fcl_random > 0 ? fmt::format("{:.0f}/{:.0f}", st[0].median / fcl_random,
                                                              st[1].median / fcl_free)
                                                : std::string("-"),
                                 st[0].min, 100.0 * valid / total);
        jn[name] = {{"random", bench::ToJson(st[0])}, {"free", bench::ToJson(st[1])},
                    {"valid_share", double(valid) / total}};
      };
      if (fcl) {
        measure("fcl", [&](const std::vector<Eigen::VectorXd>& states) {
          int v = 0;
          for (const auto& q : states) v += exact.IsStateValid(q);
          return v;
        });
      }
      if (simd) {
        measure("spheres, single", [&](const std::vector<Eigen::VectorXd>& states) {
          int v = 0;
          for (const auto& q : states) v += spheres.IsStateValid(q);
          return v;
        });
        std::vector<char> valid;
        for (const SphereChecker* c : {&spheres, &bare}) {
          measure(fmt::format("{}, {}", c == &bare ? "spheres alone" : "spheres", SimdIsaName(isa)),
                  [&](const std::vector<Eigen::VectorXd>& states) {
                    c->AreStatesValid(states, valid);
                    return static_cast<int>(std::count(valid.begin(), valid.end(), 1));
                  });
        }
      }
      // Motions: straight segments between consecutive free states, checked so that no
      // point moves more than 5 mm unchecked (the planners' resolution); states per second.
      const auto motions = [&](const std::string& name, const CollisionChecker& checker) {
        std::vector<double> rates;
        for (int b = 0; b < o_.batches; ++b) {
          const long long before = checker.checks();
          const auto t0 = Clock::now();
          int valid = 0;
          for (std::size_t k = 0; k + 1 < free[b].size() && k < 400; ++k)
            valid += checker.IsMotionValidWithin(free[b][k], free[b][k + 1], 0.005);
          rates.push_back((checker.checks() - before) /
                          std::chrono::duration<double>(Clock::now() - t0).count());
        }
        const bench::Stats st = bench::Summarise(rates);
        std::cout << fmt::format("{:>8} {:<16} {:>13.0f} states/s along motions (5 mm)\n", n,
                                 name, st.median);
        jn[name]["motions"] = bench::ToJson(st);
      };
      if (fcl) motions("fcl", exact);
      if (simd) motions(fmt::format("spheres, {}", SimdIsaName(isa)), spheres);
      if (simd) motions(fmt::format("spheres alone, {}", SimdIsaName(isa)), bare);
      if (fcl && simd && o_.agreement > 0) {
        FclCheckerOptions grown;
        grown.padding = spheres.worst_overshoot();
        const FclChecker padded(model, X_WB, obstacles, grown, &spheres.allowed());
        const FclChecker judge(model, X_WB, obstacles, {}, &spheres.allowed());
        std::vector<Eigen::VectorXd> states;
        for (int k = 0; k < o_.agreement; ++k) states.push_back(random_state());
        std::vector<char> valid, decided;
        bare.AreStatesValid(states, valid);
        spheres.AreStatesValid(states, decided);
        int false_free = 0, false_contact = 0, differ = 0;
        for (std::size_t k = 0; k < states.size(); ++k) {
          const bool free = judge.IsStateValid(states[k]);
          if (valid[k] && !free) ++false_free;
          if (!valid[k] && padded.IsStateValid(states[k])) ++false_contact;
          differ += (decided[k] != 0) != free;
        }
        std::cout << fmt::format(
            "{:>8} agreement over {} random states: {} free for the spheres alone, not for FCL; "
            "{} in contact for them, free for FCL grown by {:.1f} mm; {} answered otherwise than "
            "FCL with FCL deciding near contact\n",
            n, states.size(), false_free, false_contact, grown.padding * 1e3, differ);
        jn["agreement"] = {{"states", states.size()}, {"false_free", false_free},
                           {"false_contact", false_contact}, {"differ_decided", differ}};
        disagreements_ += false_free + false_contact + differ;
      }
    }
    std::cout << "\nside-grasp IK over random table positions (reach of r1; 11 angles x 2 hand "
                 "turns per target), the same grasps for each solver\n";
    const Scene scene = GenerateClutterScene({});
    const SceneRobot& r1 = scene.robots[0];
    const IkSolver ik(model, "panda_hand_tcp");
    const Eigen::VectorXd seed =
        Eigen::Map<const Eigen::VectorXd>(r1.initial_joints.data(), model->num_q());
    std::vector<Pose> grasps;
    std::vector<int> target_of;  // per grasp, its target
    SeededRandom rng(9);
    for (int t = 0; t < o_.ik_targets; ++t) {
      const double x = rng.Uniform(-0.40, 0.40), y = rng.Uniform(-0.45, 0.45);
      const SceneObject can{
          "can", Shape::Cylinder(0.03, 0.12), MakePose({x, y, 0.81}, 0, 0, 0), 0.2, {}};
      for (double angle : GraspAngles(11)) {
        for (bool flipped : {false, true}) {
          const auto g = MakeSideGrasp(can, r1.X_WB, angle, flipped);
          if (!g) continue;
          grasps.push_back(r1.X_WB.inverse() * g->X_WG);
          target_of.push_back(t);
        }
      }
    }
    std::cout << fmt::format("{:<34} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10}  (us)   solved   targets\n",
                             "", "min", "25 %", "median", "75 %", "95 %", "max");
    double median_failed[2] = {0, 0};
    for (const bool closed : {true, false}) {
      if (closed && !ik.has_closed_form()) continue;
      IkOptions options;
      options.closed_form = closed;
      std::vector<double> solved_us, failed_us;
      std::set<int> reached;
      for (std::size_t k = 0; k < grasps.size(); ++k) {
        const auto t0 = Clock::now();
        const IkResult r = ik.Solve(grasps[k], seed, options);
        const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
        if (r.status == IkStatus::kSolved) {
          solved_us.push_back(us);
          reached.insert(target_of[k]);
        } else {
          failed_us.push_back(us);
        }
      }
      const bench::Stats ss = bench::Summarise(solved_us), sf = bench::Summarise(failed_us);
      median_failed[closed] = sf.median;
      const char* name = closed ? "closed form" : "damped least squares";
      const std::string share = fmt::format("{}/{}", solved_us.size(), grasps.size());
      std::cout << fmt::format("{:<34} {}  {:>8} {:>9}\n", fmt::format("{} solved", name),
                               bench::Row(ss), share, fmt::format("{}/{}", reached.size(), o_.ik_targets));
      std::cout << fmt::format("{:<34} {}\n", fmt::format("{} no solution", name), bench::Row(sf));
      json["ik"][closed ? "closed_form" : "numeric"] = {
          {"targets", o_.ik_targets},       {"targets_with_grasp", reached.size()},
          {"attempts", grasps.size()},      {"solved", solved_us.size()},
          {"solved_us", bench::ToJson(ss)}, {"failed_us", bench::ToJson(sf)}};
    }
    if (median_failed[1] > 0) {
      std::cout << fmt::format("a grasp without a solution: damped least squares / closed form {:.0f}x\n",
                               median_failed[0] / median_failed[1]);
    }
    if (!o_.json.empty()) WriteReport(o_.json, json);
    return o_.require_agreement && disagreements_ > 0 ? kExitFailure : kExitOk;
  }

 private:
  Options o_;
  long long disagreements_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  return RunProcess(
      argc, argv,
      {"mrtmp-bench-motion", "bench", "collision-check and IK costs of the motion layer"},
      [&](CLI::App& app, CommonOptions&) {
        app.add_option("--json", o.json, "write the results here");
        app.add_option("--batches", o.batches, "batches of collision checks")
            ->capture_default_str();
        app.add_option("--batch-size", o.batch_size, "states per batch")->capture_default_str();
        app.add_option("--ik-targets", o.ik_targets, "random targets for the IK table")
            ->capture_default_str();
        app.add_option("--checker", o.checker, "fcl, simd (the sphere checker) or all")
            ->check(CLI::IsMember({"fcl", "simd", "all"}))
            ->capture_default_str();
        app.add_option("--agreement", o.agreement,
                       "random states per scene to compare the sphere checker with FCL (0: none)")
            ->capture_default_str();
        app.add_flag("--require-agreement", o.require_agreement,
                     "exit 1 when the sphere checker and FCL disagree on any state");
      },
      [&](const CommonOptions&) { return std::make_unique<MotionBench>(o); });
}
