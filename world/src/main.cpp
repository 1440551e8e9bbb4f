// mrtmp-world: the world-state server. It loads a scene, owns the table, the objects and
// the arms, and publishes them.
#include <CLI/CLI.hpp>

#include "world_node.h"

int main(int argc, char** argv) {
  mrtmp::world::WorldOptions options;
  return mrtmp::RunProcess(
      argc, argv,
      {"mrtmp-world", "world",
       "mrtmp world-state server: simulates the scene, executes the arms' commands and publishes "
       "the world over DDS"},
      [&](CLI::App& app, mrtmp::CommonOptions&) {
        app.add_option("--journal", options.journal,
                       "append-only journal of the world's state at every change, read back at "
                       "start (a restarted world goes on from it)");
        app.add_option("--scene", options.scene_file, "scene file (mrtmp or MoveIt YAML)")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--status-period", options.status_period,
                       "seconds between world status heartbeats")
            ->check(CLI::Range(0.01, 60.0))
            ->capture_default_str();
        app.add_flag("--stay", options.stay, "keep serving after the run has finished");
        app.add_option("--time-scale", options.time_scale,
                       "simulated seconds per wall-clock second (1 = real time, 0 = as fast as the "
                       "CPU allows)")
            ->check(CLI::Range(0.0, 1000.0))
            ->capture_default_str();
        app.add_option("--publish-rate", options.publish_rate,
                       "robot and object states per second of simulated time")
            ->check(CLI::Range(1.0, 1000.0))
            ->capture_default_str();
        app.add_option("--trace-rate", options.trace_rate,
                       "world states per second of simulated time in the trace (--trace)")
            ->check(CLI::Range(0.1, 1000.0))
            ->capture_default_str();
        app.add_flag("--stop-on-collision", options.simulation.stop_on_collision,
                     "abort a command when its arm collides (default: report it and go on)");
        app.add_flag("!--one-system", options.simulation.shard_cells,
                     "simulate every work cell in one Simbody system (default: cells no arm of "
                     "another reaches are simulated apart)");
        app.add_flag("!--no-sleep", options.simulation.sleeping,
                     "keep every object in the dynamics (slower; objects at rest otherwise sleep)");
      },
      [&](const mrtmp::CommonOptions& common) {
        return std::make_unique<mrtmp::world::WorldNode>(common, options);
      });
}
