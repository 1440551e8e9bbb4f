// The TMP loop (AND/OR network, motion layer) of the agents driving the world's
// simulation in one process: what it picks, what it moves, and that nothing collides.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/scene_generator.h"
#include "sim_port.h"

namespace mrtmp::testing {
namespace {

struct Rig {
  explicit Rig(Scene scene) : state(std::move(scene)), sim(state) {}
  world::WorldState state;
  world::Simulation sim;

  agents::TaskOutcome Pick(const std::string& robot, agents::Task task) {
    const SceneRobot* r = state.scene().FindRobot(robot);
    const std::string urdf = r->description_path.string();
    auto model = std::make_shared<const RobotModel>(LoadRobotDescription(urdf));
    const auto acc = LoadAccelerationLimits(AccelerationLimitsPath(urdf), model->description());
    agents::MotionLayer motion(model, *r,
                               Eigen::Map<const Eigen::VectorXd>(acc.data(), acc.size()));
    SimPort port(state, sim, robot);
    agents::TaskRunner runner(
        task::Domain::Load(DataDir() / "domains" / "clutter.yaml", agents::KnownActions()), motion,
        port);
    auto out = runner.Run(task);
    for (const auto& line : out.trace) std::cout << line << "\n";
    for (const auto& c : port.contacts) {
      ADD_FAILURE() << "collision " << c.body_a << " - " << c.body_b << " at " << c.time;
    }
    std::cout << fmt::format(
        "{} {}: {} {} d={} removed [{}] graph {:.3f}s search {:.4f}s motion {} in {:.2f}s exec {} "
        "sim {:.1f}s\n",
        robot, task.target, out.success ? "picked" : "failed", out.reason, out.stats.depth,
        fmt::join(out.removed, ","), out.stats.graph_s, out.stats.search_s,
        out.stats.motion_attempts, out.stats.motion_s, out.stats.executions,
        out.stats.execution_sim_s);
    return out;
  }
  ObjectStatus Status(const std::string& id) const {
    return state.objects()[state.ObjectIndex(id)].status;
  }
};

TEST(TmpSimTest, DefaultSceneBothTargets) {
  ClutterOptions o;
  o.objects = 20;
  o.seed = 1;
  Rig rig(GenerateClutterScene(o));
  const auto& targets = rig.state.scene().targets;
  ASSERT_EQ(targets.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    agents::Task t;
    t.target = targets[k];
    const auto out = rig.Pick(k == 0 ? "r1" : "r2", t);
    EXPECT_TRUE(out.success) << out.reason;
    EXPECT_EQ(rig.Status(t.target), ObjectStatus::kInSafeRegion);
  }
}

}  // namespace
}  // namespace mrtmp::testing
