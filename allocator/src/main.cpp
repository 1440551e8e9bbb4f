// mrtmp-allocator: the central allocator. It sees the live agents, announces the targets
// of each round and decides when the run is over.
#include <CLI/CLI.hpp>

#include "allocator_node.h"

int main(int argc, char** argv) {
  mrtmp::allocator::AllocatorOptions options;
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
                       "seconds the agents have to answer an announcement")
            ->check(CLI::Range(0.1, 3600.0))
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
