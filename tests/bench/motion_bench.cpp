// mrtmp-bench-motion: the motion layer's costs on this machine, one core.
//   1. collision checks per second: one Panda at its table with 6, 20 and 64 objects;
//   2. IK for side grasps over random table positions: success rate and solve time.
// Prints tables (medians and percentiles of repeated batches) and writes JSON.
#include <chrono>
#include <iostream>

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

using namespace mrtmp;
using namespace mrtmp::motion;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  std::string json;
  int batches = 9;
  int batch_size = 2000;
  int ik_targets = 300;
};

class MotionBench : public Role {
 public:
  explicit MotionBench(Options o) : o_(o) {}

  int Run(StopSignal&) override {
    auto model = std::make_shared<const RobotModel>(
        LoadRobotDescription(ResolveDataUri("mrtmp://robots/panda.urdf", {}).string()));
    nlohmann::json json;
    std::cout
        << "collision checks per second (one Panda at the table, random states within limits)\n";
    std::cout << fmt::format("{:>8} {:>10} {:>12} {:>12} {:>12}\n", "objects", "obstacles",
                             "median/s", "min/s", "max/s");
    for (int n : {6, 20, 64}) {
      ClutterOptions c;
      c.objects = n;
      c.seed = 3;
      const Scene scene = GenerateClutterScene(c);
      FclChecker checker(model, scene.robots[0].X_WB, SceneObstacles(scene));
      SeededRandom rng(5);
      std::vector<double> rates;
      int valid = 0, total = 0;
      for (int b = 0; b < o_.batches; ++b) {
        std::vector<Eigen::VectorXd> states;
        for (int k = 0; k < o_.batch_size; ++k) {
          Eigen::VectorXd q = scene.robots[0].initial_joints.size()
                                  ? Eigen::Map<const Eigen::VectorXd>(
                                        scene.robots[0].initial_joints.data(), model->num_q())
                                  : Eigen::VectorXd(model->num_q());
          for (int i = 0; i < 7; ++i) q[i] = rng.Uniform(model->lower()[i], model->upper()[i]);
          states.push_back(q);
        }
        const auto t0 = Clock::now();
        for (const auto& q : states) valid += checker.IsStateValid(q);
        total += o_.batch_size;
        rates.push_back(o_.batch_size / std::chrono::duration<double>(Clock::now() - t0).count());
      }
      const bench::Stats s = bench::Summarise(rates);
      std::cout << fmt::format(
          "{:>8} {:>10} {:>12.0f} {:>12.0f} {:>12.0f}   ({:.0f} % of states valid)\n", n,
          scene.objects.size() + 1, s.median, s.min, s.max, 100.0 * valid / total);
      json["collision_checks_per_s"][std::to_string(n)] = bench::ToJson(s);
    }

    std::cout << "\nside-grasp IK over random table positions (reach of r1; 11 angles x 2 hand "
                 "turns per target)\n";
    const Scene scene = GenerateClutterScene({});
    const SceneRobot& r1 = scene.robots[0];
    const IkSolver ik(model, "panda_hand_tcp");
    Eigen::VectorXd seed =
        Eigen::Map<const Eigen::VectorXd>(r1.initial_joints.data(), model->num_q());
    SeededRandom rng(9);
    std::vector<double> solved_us, failed_us;
    int targets_with_grasp = 0, attempts = 0, solved = 0;
    for (int t = 0; t < o_.ik_targets; ++t) {
      const double x = rng.Uniform(-0.40, 0.40), y = rng.Uniform(-0.45, 0.45);
      const SceneObject can{
          "can", Shape::Cylinder(0.03, 0.12), MakePose({x, y, 0.81}, 0, 0, 0), 0.2, {}};
      bool any = false;
      for (double angle : GraspAngles(11)) {
        for (bool flipped : {false, true}) {
          const auto g = MakeSideGrasp(can, r1.X_WB, angle, flipped);
          if (!g) continue;
          ++attempts;
          const auto t0 = Clock::now();
          const IkResult r = ik.Solve(r1.X_WB.inverse() * g->X_WG, seed);
          const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
          if (r.status == IkStatus::kSolved) {
            ++solved;
            any = true;
            solved_us.push_back(us);
          } else {
            failed_us.push_back(us);
          }
        }
      }
      targets_with_grasp += any;
    }
    const bench::Stats ss = bench::Summarise(solved_us), sf = bench::Summarise(failed_us);
    std::cout << fmt::format(
        "{} targets, {} with a reachable grasp; {} of {} grasps solved ({:.0f} %)\n", o_.ik_targets,
        targets_with_grasp, solved, attempts, 100.0 * solved / std::max(1, attempts));
    std::cout << fmt::format("{:<16} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10}  (us)\n", "", "min",
                             "25 %", "median", "75 %", "95 %", "max");
    std::cout << fmt::format("{:<16} {}\n", "solved", bench::Row(ss));
    std::cout << fmt::format("{:<16} {}\n", "no solution", bench::Row(sf));
    json["ik"] = {{"targets", o_.ik_targets},       {"targets_with_grasp", targets_with_grasp},
                  {"attempts", attempts},           {"solved", solved},
                  {"solved_us", bench::ToJson(ss)}, {"failed_us", bench::ToJson(sf)}};
    if (!o_.json.empty()) WriteReport(o_.json, json);
    return kExitOk;
  }

 private:
  Options o_;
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
      },
      [&](const CommonOptions&) { return std::make_unique<MotionBench>(o); });
}
