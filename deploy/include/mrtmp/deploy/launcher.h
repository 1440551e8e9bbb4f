#pragma once

/// @file
/// `mrtmp run`: resolves the scene, starts the world, the allocator and one agent per
/// robot as child processes, streams their logs, waits for the run to end, and merges
/// their reports into one.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mrtmp/common/process.h"
#include "mrtmp/common/scene.h"
#include "mrtmp/common/scene_generator.h"
#include "mrtmp/deploy/deployment.h"

namespace mrtmp::deploy {

struct RunOptions {
  std::string scene_file;  ///< --scene; empty: generate
  /// --objects (default 20, the paper's middle size), --seed, --clutter, --robots
  ClutterOptions clutter = [] {
    ClutterOptions c;
    c.objects = 20;
    return c;
  }();
  bool robots_given = false;          ///< --robots was given
  std::vector<std::string> targets;   ///< --targets
  std::optional<int> num_targets;     ///< --num-targets
  std::optional<int> domain;          ///< --domain; empty: a free one is picked
  std::string report_file;            ///< --report; default <run dir>/report.json
  std::string run_dir;                ///< --run-dir; default a new /tmp/mrtmp-run-XXXXXX
  std::vector<std::string> agents;    ///< --agents; empty: every robot of the scene
  double timeout = 300.0;             ///< --timeout, s for the whole run
  double agent_wait = 20.0;           ///< --agent-wait, passed to the allocator
  double ack_timeout = 5.0;           ///< --ack-timeout, passed to the allocator
  double bid_timeout = 15.0;          ///< --bid-timeout, passed to the allocator
  double worker_timeout = 30.0;       ///< --worker-timeout, passed to every agent
  std::string grasps = "all";         ///< --grasps, passed to every agent
  std::string checker = "fcl";        ///< --checker, passed to every agent
  double corner_deviation = 0.05;     ///< --corner-deviation, passed to every agent
  std::string ik = "closed";          ///< --ik, passed to every agent
  double time_scale = 0.0;            ///< --time-scale, passed to the world (0: as fast as it can)
  std::string allocation = "greedy";  ///< --allocation, passed to the allocator
  bool split_subtasks = false;        ///< --split-subtasks, passed to the allocator
  std::string double_counting = "paper";  ///< --double-counting, passed to the allocator
  /// --reach: the feasibility oracle's verdicts, target id -> {feasible, reason, robots},
  /// for the resolved scene before the roles start. Each target of the report then says
  /// whether it was oracle-feasible (`oracle`), and the summary marks a failed target that
  /// was. Empty: not asked. (The `mrtmp` command sets it; the launcher knows no planner.)
  std::function<nlohmann::json(const Scene&)> reach;
  /// --secure: DDS-Security for every role. The material is the common option --security
  /// DIR when given (identities missing there are added if DIR holds the CA keys), else
  /// made for the run in <run dir>/security by deploy/security/make-security.sh.
  bool secure = false;
  /// --progress: a progress line (elapsed, targets picked, objects re-arranged) under the
  /// streamed logs: "auto" (when the output is a terminal), "on" or "off".
  std::string progress = "auto";
  /// --no-trace turns it off: every role appends its trace events to
  /// <run dir>/trace-<role>.jsonl, merged into <run dir>/trace.jsonl at the end (`mrtmp
  /// view` draws it).
  bool trace = true;
  /// --restart: the roles the launcher restarts when a signal kills them during the run
  /// ("agents", "allocator", "world").
  std::vector<std::string> restart = {"allocator", "world"};
  /// --launch-prefix ROLE=COMMAND: run the world, the allocator or a robot's agent under a
  /// command (its words), e.g. {"r1", {"ip", "netns", "exec", "h2"}}.
  std::map<std::string, std::vector<std::string>> launch_prefix;
  std::string bin_dir;  ///< where the role executables are (default: beside mrtmp)
  /// --deployment FILE: the roles on the hosts the file names (see UseDeployment).
  std::optional<Deployment> deployment;
};

/// Applies a deployment to a run's options: its scene unless --scene was given, its agents
/// unless --agents, its domain unless --domain, and each role under its host's exec
/// command. The run then writes <run dir>/multihost.xml (MultihostProfile) for every role
/// and starts the discovery server on its host. Throws ConfigError when an option
/// contradicts the file (an agent it does not place, a --launch-prefix of a placed role).
void UseDeployment(Deployment d, RunOptions& options);

/// The scene a run serves: loaded (and validated) or generated, with the requested
/// targets, checked for a run. Throws ConfigError naming the option or field at fault.
Scene ResolveRunScene(const RunOptions& options);

class Launcher : public Role {
 public:
  /// Resolves everything that can be wrong before any process starts (throws ConfigError).
  Launcher(const CommonOptions& common, RunOptions options);
  int Run(StopSignal& stop) override;

 private:
  struct RunState;  // one run's children, faults and verdict
  // The run directory with the resolved scene; returns the scene's path.
  std::string PrepareRunDirectory();
  void StartRoles(RunState& run, const std::string& scene_path);
  // Restarts, faults and the end of the run, until every role has ended.
  void Supervise(RunState& run, StopSignal& stop);
  // The run's report; settles run.success and run.summary.
  nlohmann::json FinishReport(RunState& run, const nlohmann::json& reach);

  CommonOptions common_;
  RunOptions options_;
  Scene scene_;
  std::vector<std::string> agents_;
};

}  // namespace mrtmp::deploy
