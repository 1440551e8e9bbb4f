// mrtmp-agent: one robot's agent. It rebuilds the world from the world-state server,
// negotiates its targets with the allocator, and plans and executes its own motions.
#include <map>

#include <CLI/CLI.hpp>

#include "agent_node.h"

int main(int argc, char** argv) {
  mrtmp::agents::AgentOptions options;
  return mrtmp::RunProcess(
      argc, argv,
      {"mrtmp-agent", "agent",
       "mrtmp agent: one robot's task and motion planner (fault injection: SIGUSR1 "
       "makes it hang, alive to DDS but making no progress; SIGRTMIN+1 hangs its worker "
       "thread only; SIGUSR2 lets it go on)"},
      [&](CLI::App& app, mrtmp::CommonOptions& common) {
        app.add_option("--robot", common.instance, "robot id of the scene this agent drives")
            ->required();
        app.add_option("--wait", options.wait,
                       "seconds to wait for the world and the allocator before giving up")
            ->check(CLI::Range(0.1, 3600.0))
            ->capture_default_str();
        app.add_option("--task-domain", options.task_domain,
                       "AND/OR graph domain file (mrtmp:// is the data directory)")
            ->capture_default_str();
        app.add_option("--plan-budget", options.plan_budget, "seconds per transit motion plan")
            ->check(CLI::Range(0.05, 600.0))
            ->capture_default_str();
        static const std::map<std::string, mrtmp::motion::GraspSet> kGrasps = {
            {"all", mrtmp::motion::GraspSet::kAll}, {"side", mrtmp::motion::GraspSet::kSide}};
        app.add_option("--grasps", options.grasps,
                       "grasp families the hand tries: all (side grasps, then from above: "
                       "top and lying) or side (the paper's side grasps only)")
            ->transform(CLI::CheckedTransformer(kGrasps, CLI::ignore_case))
            ->capture_default_str();
        app.add_option("--checker", options.checker,
                       "collision checker of every geometric query: fcl (exact primitives) or "
                       "spheres (SIMD sphere checker)")
            ->check(CLI::IsMember({"fcl", "spheres"}))
            ->capture_default_str();
        app.add_option("--corner-deviation", options.corner_deviation,
                       "rad each corner of a motion may be rounded by, so that the arm passes "
                       "its waypoints without stopping (re-checked; 0: always stop)")
            ->check(CLI::Range(0.0, 0.5))
            ->capture_default_str();
        app.add_option(
               "--ik", options.ik,
               "inverse kinematics of grasps, pre-grasps, places, plans and obstacle "
               "selection: closed (the closed form where the arm has one, the "
               "default robot's) or numeric (damped least squares alone; straight moves always "
               "use it)")
            ->check(CLI::IsMember({"closed", "numeric"}))
            ->capture_default_str();
        app.add_option("--worker-timeout", options.worker_timeout,
                       "seconds the worker thread may show no progress before the agent "
                       "aborts itself so that its targets go to the others (0: never)")
            ->check(CLI::Range(0.0, 3600.0))
            ->capture_default_str();
        app.add_option("--grant-timeout", options.grant_timeout,
                       "seconds a motion claim waits for the other agents' grants before it is "
                       "withdrawn and the motion planned again")
            ->check(CLI::Range(0.1, 600.0))
            ->capture_default_str();
      },
      [&](const mrtmp::CommonOptions& common) {
        return std::make_unique<mrtmp::agents::AgentNode>(common, options);
      });
}
