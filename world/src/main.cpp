// mrtmp-world: the world-state server. It loads a scene, owns the table, the objects and
// the arms, and publishes them.
#include <CLI/CLI.hpp>

#include "world_node.h"

int main(int argc, char** argv) {
  mrtmp::world::WorldOptions options;
  return mrtmp::RunProcess(
      argc, argv,
      {"mrtmp-world", "world", "mrtmp world-state server: loads a scene and publishes it over DDS"},
      [&](CLI::App& app, mrtmp::CommonOptions&) {
        app.add_option("--scene", options.scene_file, "scene file (mrtmp or MoveIt YAML)")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--status-period", options.status_period,
                       "seconds between world status heartbeats")
            ->check(CLI::Range(0.01, 60.0))
            ->capture_default_str();
        app.add_flag("--stay", options.stay, "keep serving after the run has finished");
      },
      [&](const mrtmp::CommonOptions& common) {
        return std::make_unique<mrtmp::world::WorldNode>(common, options);
      });
}
