// mrtmp-allocator: the central allocator. It sees the live agents, announces the targets
// of each round and decides when the run is over.
#include <map>

#include <CLI/CLI.hpp>

#include "allocator_node.h"

int main(int argc, char** argv) {
  mrtmp::allocator::AllocatorOptions options;
  options.coordinator.defer_allocation = true;  // searched outside the node's lock
  return mrtmp::RunProcess(
      argc, argv,
      {"mrtmp-allocator", "allocator",
       "mrtmp allocator: announces the targets to the live agents and runs the allocation"},
      [&](CLI::App& app, mrtmp::CommonOptions&) {
        app.add_option("--agent-wait", options.coordinator.agent_wait,
                       "seconds to wait, once the scene is known, for an agent of every robot")
            ->check(CLI::Range(0.0, 3600.0))
            ->capture_default_str();
        app.add_option("--ack-timeout", options.coordinator.ack_timeout,
                       "seconds the agents have to accept an allocation before it is sent "
                       "again (an agent alive is waited for)")
            ->check(CLI::Range(0.1, 3600.0))
            ->capture_default_str();
        app.add_option(
               "--bid-timeout", options.coordinator.bid_timeout,
               "seconds the invited agents have to bid for every target; past it, one still "
               "bidding is waited for, the others are left out of the round")
            ->check(CLI::Range(0.1, 3600.0))
            ->capture_default_str();
        static const std::map<std::string, mrtmp::allocator::AllocationMode> kModes = {
            {"greedy", mrtmp::allocator::AllocationMode::kGreedy},
            {"optimal", mrtmp::allocator::AllocationMode::kOptimal},
            {"makespan", mrtmp::allocator::AllocationMode::kMakespan}};
        app.add_option("--allocation", options.coordinator.allocation.mode,
                       "greedy (the paper's), optimal (best combined utility) or makespan (fewest "
                       "re-arrangements for the busiest robot)")
            ->transform(CLI::CheckedTransformer(kModes, CLI::ignore_case))
            ->capture_default_str();
        static const std::map<std::string, mrtmp::allocator::DoubleCounting> kRules = {
            {"paper", mrtmp::allocator::DoubleCounting::kPaper},
            {"set", mrtmp::allocator::DoubleCounting::kSet}};
        app.add_option("--double-counting", options.coordinator.allocation.double_counting,
                       "paper (sec. 3.2: another robot's objects count only for tasks that "
                       "start after its task is done) or set (every earlier task's objects)")
            ->transform(CLI::CheckedTransformer(kRules, CLI::ignore_case))
            ->capture_default_str();
        app.add_flag("--split-subtasks", options.coordinator.allocation.split_subtasks,
                     "share a target's blockers between robots with the same utility for it");
        app.add_option("--allocation-seed", options.coordinator.allocation.seed,
                       "seed of the target order and of random tie breaks")
            ->capture_default_str();
        app.add_option("--journal", options.journal,
                       "append-only journal of the run's state, read back at start (a restarted "
                       "allocator goes on from it)");
        app.add_option("--hang-timeout", options.hang_timeout,
                       "seconds without an agent's status (it writes one every second) after "
                       "which it counts as hung and its targets go to the others; 0: never")
            ->check(CLI::Range(0.0, 3600.0))
            ->capture_default_str();
        app.add_option("--linger", options.linger,
                       "seconds to wait, once finished, for the other roles to leave")
            ->check(CLI::Range(0.0, 60.0))
            ->capture_default_str();
      },
      [&](const mrtmp::CommonOptions& common) {
        return std::make_unique<mrtmp::allocator::AllocatorNode>(common, options);
      });
}
