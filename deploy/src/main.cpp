// mrtmp: the launcher and tools.
//   mrtmp run ...             start a whole run: world, allocator, one agent per robot
//   mrtmp scene generate ...  write a generated clutter scene
//   mrtmp scene check FILE    validate a scene file
//   mrtmp add-targets ID...   ask the allocator of a running run to pick more targets
//   mrtmp deploy units FILE   write systemd units for the hosts of a deployment file
//   mrtmp view TRACE          write the replay page of a run's trace
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include "add_targets.h"
#include "mrtmp/agents/feasibility_oracle.h"
#include "mrtmp/common/logging.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/scene.h"
#include "mrtmp/deploy/deployment.h"
#include "mrtmp/deploy/launcher.h"
#include "mrtmp/deploy/replay_page.h"

namespace {

using mrtmp::ClutterOptions;

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  for (char ch : text + ",") {
    if (ch == ',') {
      if (!item.empty()) out.push_back(item);
      item.clear();
    } else if (ch != ' ') {
      item += ch;
    }
  }
  return out;
}

// The robot models of the data directory, for the help text.
std::string RobotModelNames() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(mrtmp::DataDir() / "robots", ec))
    if (e.path().extension() == ".urdf") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "));
}

void AddGeneratorOptions(CLI::App* cmd, ClutterOptions& c) {
  cmd->add_option("--objects", c.objects, "number of objects of a generated scene")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--seed", c.seed, "seed of the generator (and of target picks)")
      ->capture_default_str();
  cmd->add_option("--clutter", c.clutter, "degree of clutter in [0, 1]")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--box-fraction", c.box_fraction, "share of boxes among the objects")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--cells", c.cells,
                  "K work cells: tables 3 m apart with two arms each (robots r1, r2 at "
                  "cell1, ...); --objects and --num-targets count per cell")
      ->check(CLI::Range(1, 64));
  cmd->add_option_function<std::string>(
      "--robot-models",
      [&c](const std::string& list) {
        c.robot_descriptions.clear();
        for (const auto& name : SplitList(list))
          c.robot_descriptions.push_back(mrtmp::RobotModelUri(name));
        if (c.robot_descriptions.empty())
          throw CLI::ValidationError("--robot-models", "names no robot model");
      },
      "comma-separated robot models of a generated scene, cycled over its robots: a name "
      "(robots/<name>.urdf of the data directory, which has " +
          RobotModelNames() + ") or a URDF path");
}

// `mrtmp scene generate`: prints or writes the scene.
class GenerateScene : public mrtmp::Role {
 public:
  GenerateScene(ClutterOptions c, std::string out) : c_(std::move(c)), out_(std::move(out)) {}
  int Run(mrtmp::StopSignal&) override {
    const mrtmp::Scene scene = mrtmp::GenerateClutterScene(c_);
    const std::string yaml = mrtmp::SceneToYaml(scene);
    if (out_.empty()) {
      std::cout << yaml;
    } else {
      mrtmp::WriteFileAtomically(out_, yaml);
      spdlog::info("wrote {} ({} objects, targets {})", out_, scene.objects.size(),
                   fmt::join(scene.targets, ","));
    }
    return mrtmp::kExitOk;
  }

 private:
  ClutterOptions c_;
  std::string out_;
};

// `mrtmp scene check`: validates and summarises a scene file; with --reach, also whether
// each target can be picked and delivered at all (the feasibility oracle).
class CheckScene : public mrtmp::Role {
 public:
  CheckScene(std::string file, bool reach) : file_(std::move(file)), reach_(reach) {}
  int Run(mrtmp::StopSignal&) override {
    std::vector<std::string> warnings;
    const mrtmp::Scene scene = mrtmp::LoadScene(file_, {}, &warnings);
    for (const auto& w : warnings) spdlog::warn("{}", w);
    std::cout << fmt::format(
        "{}: scene '{}' is valid: {} objects, {} fixtures, {} robots, {} safe "
        "regions, targets [{}], digest {}\n",
        file_, scene.name, scene.objects.size(), scene.fixtures.size(), scene.robots.size(),
        scene.safe_regions.size(), fmt::join(scene.targets, ", "), mrtmp::SceneDigest(scene));
    for (const auto& p : mrtmp::ValidateSceneForRun(scene))
      std::cout << "note: " << p.what() << "\n";
    if (reach_) PrintReach(scene);
    return mrtmp::kExitOk;
  }

 private:
  static void PrintReach(const mrtmp::Scene& scene) {
    mrtmp::agents::FeasibilityOracle oracle(scene);
    for (const auto& t : oracle.CheckTargets()) {
      std::vector<std::string> robots;
      for (const auto& v : t.robots) {
        robots.push_back(v.feasible ? fmt::format("{} at {:.2f} rad to {}", v.robot, v.angle, v.slot)
                                    : fmt::format("{} not: {}", v.robot, v.reason));
      }
      std::cout << fmt::format("reach {}: {} ({})\n", t.target,
                               t.feasible ? "feasible" : "infeasible", fmt::join(robots, "; "));
    }
  }

  std::string file_;
  bool reach_ = false;
};

// The feasibility oracle's verdicts for each target of `scene`, as a run's report keeps
// them.
nlohmann::json ReachOf(const mrtmp::Scene& scene, mrtmp::motion::GraspSet grasps,
                       bool closed_ik) {
  mrtmp::agents::MotionLayerOptions options;
  options.grasps = grasps;
  options.ik.closed_form = options.planner.ik.closed_form = closed_ik;
  mrtmp::agents::FeasibilityOracle oracle(scene, options);
  nlohmann::json out = nlohmann::json::object();
  for (const auto& t : oracle.CheckTargets()) {
    nlohmann::json robots = nlohmann::json::object();
    for (const auto& v : t.robots) {
      robots[v.robot] = {{"feasible", v.feasible}, {"reason", v.reason}, {"slot", v.slot},
                         {"angle", v.angle}};
    }
    out[t.target] = {{"feasible", t.feasible}, {"reason", t.reason}, {"robots", robots}};
  }
  return out;
}

// `mrtmp deploy units`: a directory per host with its units, profile and install script.
class WriteUnits : public mrtmp::Role {
 public:
  WriteUnits(std::string file, std::string out) : file_(std::move(file)), out_(std::move(out)) {}
  int Run(mrtmp::StopSignal&) override {
    const auto d = mrtmp::deploy::LoadDeployment(file_);
    if (d.scene.empty()) {
      throw mrtmp::ConfigError(file_, "scene", "", "the units need the world's scene file");
    }
    // The scene as a run would serve it (checked, safe regions added to a MoveIt scene,
    // robot descriptions made absolute): a broken one fails here, not on the world's host.
    mrtmp::deploy::RunOptions run;
    run.scene_file = d.scene;
    const mrtmp::Scene scene = mrtmp::deploy::ResolveRunScene(run);
    for (const auto& id : d.Agents()) {
      if (!scene.FindRobot(id)) {
        throw mrtmp::ConfigError(file_, "hosts", "agent " + id,
                                 fmt::format("scene '{}' has no such robot", scene.name));
      }
    }
    std::error_code ec;
    if (std::filesystem::exists(out_) && !std::filesystem::is_empty(out_, ec)) {
      throw mrtmp::ConfigError("command line", "--output", out_,
                               "not empty: old units there would be installed too");
    }
    auto files = mrtmp::deploy::SystemdUnits(d, mrtmp::deploy::MultihostProfile(d));
    files[d.HostOf("world")->name + "/scene.yaml"] = mrtmp::SceneToYaml(scene);
    for (const auto& [path, text] : files) {
      const auto target = std::filesystem::path(out_) / path;
      std::filesystem::create_directories(target.parent_path());
      mrtmp::WriteFileAtomically(target.string(), text);
      if (target.extension() == ".sh") {
        std::filesystem::permissions(target,
                                     std::filesystem::perms::owner_exec |
                                         std::filesystem::perms::group_exec |
                                         std::filesystem::perms::others_exec,
                                     std::filesystem::perm_options::add);
      }
    }
    for (const auto& h : d.hosts) {
      std::cout << fmt::format("{}/{}: {} ({}); on that host run {}/{}/install.sh as root\n", out_,
                               h.name, fmt::join(h.roles, ", "), h.address, out_, h.name);
    }
    return mrtmp::kExitOk;
  }

 private:
  std::string file_;
  std::string out_;
};

class ViewTrace : public mrtmp::Role {
 public:
  ViewTrace(std::string trace, std::string out) : trace_(std::move(trace)), out_(std::move(out)) {}
  int Run(mrtmp::StopSignal&) override {
    if (out_.empty()) out_ = std::filesystem::path(trace_).replace_extension(".html").string();
    const auto page = mrtmp::deploy::WritePage(trace_, out_);
    std::cout << fmt::format("{}: {} events, {} world states, {:.1f} MB; open it in a browser\n",
                             page.file, page.events, page.world_states, page.bytes / 1e6);
    return mrtmp::kExitOk;
  }

 private:
  std::string trace_;
  std::string out_;
};

}  // namespace

int main(int argc, char** argv) {
  mrtmp::deploy::RunOptions run;
  std::string targets, agents, out, check_file;
  int num_targets = 0;
  CLI::App* run_cmd = nullptr;
  CLI::App* generate_cmd = nullptr;
  CLI::App* check_cmd = nullptr;
  bool check_reach = false;
  bool run_reach = false;
  CLI::App* add_cmd = nullptr;
  CLI::App* units_cmd = nullptr;
  CLI::App* view_cmd = nullptr;
  std::string trace_file;
  std::string deployment_file;
  std::vector<std::string> add_targets;
  std::vector<std::string> restart = {"allocator", "world"};
  std::vector<std::string> prefixes;
  double add_wait = 10.0;
  CLI::Option* domain_opt = nullptr;
  CLI::Option* robots_opt = nullptr;
  CLI::Option* num_targets_opt = nullptr;
  ClutterOptions generate;
  return mrtmp::RunProcess(
      argc, argv, {"mrtmp", "launcher", "mrtmp: multi-robot task and motion planning"},
      [&](CLI::App& app, mrtmp::CommonOptions&) {
        app.require_subcommand(1);
        domain_opt = app.get_option("--domain");
        domain_opt->description("DDS domain id (run: default a free one in 100-232)");
        app.fallthrough();

        run_cmd = app.add_subcommand(
            "run", "start a run: the world, the allocator and one agent per robot");
        run_cmd
            ->add_option("--scene", run.scene_file,
                         "scene file (mrtmp or MoveIt YAML); default: generate one")
            ->check(CLI::ExistingFile);
        AddGeneratorOptions(run_cmd, run.clutter);
        robots_opt =
            run_cmd->add_option("--robots", run.clutter.robots, "robots of a generated scene")
                ->check(CLI::Range(1, 256))
                ->capture_default_str()
                ->excludes("--cells");
        run_cmd->add_option("--targets", targets,
                            "comma-separated target ids (replace the scene's)");
        num_targets_opt =
            run_cmd->add_option("--num-targets", num_targets, "number of targets, drawn at random");
        run_cmd->get_option("--targets")->excludes(num_targets_opt);
        run_cmd->add_option(
            "--agents", agents,
            "comma-separated robots to launch agents for (default all; start the others by hand)");
        run_cmd->add_option("--report", run.report_file,
                            "write the run's JSON report here (default <run dir>/report.json)");
        run_cmd->add_option(
            "--run-dir", run.run_dir,
            "directory for the resolved scene, reports and logs (default: a new one in /tmp)");
        run_cmd->add_option("--timeout", run.timeout, "seconds the whole run may take")
            ->check(CLI::Range(1.0, 86400.0))
            ->capture_default_str();
        run_cmd
            ->add_option("--agent-wait", run.agent_wait,
                         "seconds the allocator waits for every robot's agent")
            ->check(CLI::Range(0.0, 3600.0))
            ->capture_default_str();
        run_cmd
            ->add_option("--ack-timeout", run.ack_timeout,
                         "seconds the agents have to accept an allocation before it is sent "
                         "again (an agent alive is waited for)")
            ->check(CLI::Range(0.1, 3600.0))
            ->capture_default_str();
        run_cmd
            ->add_option("--bid-timeout", run.bid_timeout,
                         "seconds the agents have to bid for every target (one still bidding "
                         "is waited for)")
            ->check(CLI::Range(0.1, 3600.0))
            ->capture_default_str();
        run_cmd
            ->add_option("--worker-timeout", run.worker_timeout,
                         "seconds an agent's worker thread may show no progress before the "
                         "agent aborts itself and its targets go to the others (0: never)")
            ->check(CLI::Range(0.0, 3600.0))
            ->capture_default_str();
        run_cmd
            ->add_option("--allocation", run.allocation,
                         "allocation mode: greedy (the paper's), optimal or makespan")
            ->check(CLI::IsMember({"greedy", "optimal", "makespan"}))
            ->capture_default_str();
        run_cmd
            ->add_option("--grasps", run.grasps,
                         "grasp families the agents try: all (side grasps, then from above: "
                         "top and lying) or side (the paper's side grasps only)")
            ->check(CLI::IsMember({"all", "side"}))
            ->capture_default_str();
        run_cmd
            ->add_option("--checker", run.checker,
                         "collision checker of the agents' geometric queries: fcl (exact "
                         "primitives) or spheres (the SIMD sphere checker)")
            ->check(CLI::IsMember({"fcl", "spheres"}))
            ->capture_default_str();
        run_cmd
            ->add_option(
                "--ik", run.ik,
                "the agents' inverse kinematics: closed (the closed form where the "
                "arm has one, the default robot's) or numeric (damped least squares alone)")
            ->check(CLI::IsMember({"closed", "numeric"}))
            ->capture_default_str();
        run_cmd
            ->add_option("--corner-deviation", run.corner_deviation,
                         "rad each corner of the agents' motions may be rounded by, so that the "
                         "arms pass their waypoints without stopping (re-checked; 0: always "
                         "stop)")
            ->check(CLI::Range(0.0, 0.5))
            ->capture_default_str();
        run_cmd
            ->add_option("--double-counting", run.double_counting,
                         "paper (sec. 3.2: another robot's objects count only for tasks that "
                         "start after its task is done) or set (every earlier task's objects)")
            ->check(CLI::IsMember({"paper", "set"}))
            ->capture_default_str();
        run_cmd
            ->add_option("--restart", restart,
                         "roles to restart when a signal kills them during the run: agents, "
                         "allocator, world, or none (1, 2, 4, 8 s after; at most 5 times)")
            ->delimiter(',')
            ->check(CLI::IsMember({"agents", "allocator", "world", "none"}))
            ->capture_default_str();
        run_cmd->add_option("--deployment", deployment_file,
                            "deployment file (YAML): the host each role runs on and how to "
                            "start a command there; every role then uses the multi-host "
                            "profile with a discovery server (see \"Running on several "
                            "machines\")");
        run_cmd->add_option("--launch-prefix", prefixes,
                            "ROLE=COMMAND: start ROLE (world, allocator or a robot id) under "
                            "COMMAND, e.g. r1='ip netns exec h2' (repeatable)");
        run_cmd->add_flag("--reach", run_reach,
                          "first ask the feasibility oracle whether each target can be picked and "
                          "delivered with every other movable object removed; the report and "
                          "the summary then say which failed targets were feasible");
        run_cmd->add_flag("--secure", run.secure,
                          "DDS-Security for every role: each authenticates with its own "
                          "certificate and may publish only its own topics; the material is "
                          "made for the run in <run dir>/security unless --security DIR has it");
        run_cmd
            ->add_option("--progress", run.progress,
                         "a progress line under the logs: auto (when the output is a terminal), "
                         "on or off")
            ->check(CLI::IsMember({"auto", "on", "off"}))
            ->capture_default_str();
        run_cmd->add_flag("!--no-trace", run.trace,
                          "write no trace (by default <run dir>/trace.jsonl, for mrtmp view)");
        run_cmd->add_flag("--split-subtasks", run.split_subtasks,
                          "share a target's blockers between robots with the same utility for it");
        run_cmd
            ->add_option(
                "--time-scale", run.time_scale,
                "simulated seconds per wall second in the world (0: as fast as the CPU allows)")
            ->check(CLI::Range(0.0, 1000.0))
            ->capture_default_str();
        run_cmd->add_option(
            "--bin-dir", run.bin_dir,
            "directory of mrtmp-world, mrtmp-allocator, mrtmp-agent (default: beside mrtmp)");

        auto* scene_cmd = app.add_subcommand("scene", "generate or check scene files");
        scene_cmd->require_subcommand(1);
        generate_cmd = scene_cmd->add_subcommand("generate", "write a seeded clutter scene (YAML)");
        AddGeneratorOptions(generate_cmd, generate);
        generate_cmd->add_option("--robots", generate.robots, "robots")
            ->check(CLI::Range(1, 256))
            ->capture_default_str()
            ->excludes("--cells");
        generate_cmd->add_option("--num-targets", generate.num_targets,
                                 "targets (default 2, fewer for smaller scenes)");
        generate_cmd->add_option("-o,--output", out, "file to write (default: standard output)");
        check_cmd =
            scene_cmd->add_subcommand("check", "validate a scene file (mrtmp or MoveIt YAML)");
        check_cmd->add_option("file", check_file, "scene file")->required();
        check_cmd->add_flag("--reach", check_reach,
                            "also say, per target and robot, whether it can be picked and "
                            "delivered with every other movable object removed (the agents' "
                            "grasps, IK and planner)");

        auto* deploy_cmd = app.add_subcommand("deploy", "multi-host deployments");
        deploy_cmd->require_subcommand(1);
        units_cmd = deploy_cmd->add_subcommand(
            "units", "write each host's systemd units, profile and install script");
        units_cmd->add_option("file", deployment_file, "deployment file")->required();
        units_cmd->add_option("-o,--output", out, "directory to write (one per host in it)")
            ->required();
        view_cmd = app.add_subcommand(
            "view", "write a self-contained HTML replay of a run's trace (works offline)");
        view_cmd->add_option("trace", trace_file, "trace file (<run dir>/trace.jsonl)")->required();
        view_cmd->add_option("-o,--output", out,
                             "page to write (default: the trace's name, .html)");
        add_cmd = app.add_subcommand(
            "add-targets", "ask the allocator of a running run (--domain) to pick more targets");
        add_cmd->add_option("targets", add_targets, "object ids")->required();
        add_cmd->add_option("--wait", add_wait, "seconds to wait for the allocator's answer")
            ->check(CLI::Range(0.1, 3600.0))
            ->capture_default_str();
      },
      [&](const mrtmp::CommonOptions& common) -> std::unique_ptr<mrtmp::Role> {
        if (generate_cmd->parsed()) {
          if (generate_cmd->get_option("--num-targets")->count() == 0) {
            generate.num_targets = std::min(generate.num_targets, generate.objects);
          }
          return std::make_unique<GenerateScene>(generate, out);
        }
        if (check_cmd->parsed()) return std::make_unique<CheckScene>(check_file, check_reach);
        if (units_cmd->parsed()) return std::make_unique<WriteUnits>(deployment_file, out);
        if (view_cmd->parsed()) return std::make_unique<ViewTrace>(trace_file, out);
        if (add_cmd->parsed()) {
          if (domain_opt->count() == 0) {
            throw mrtmp::ConfigError("command line", "--domain", "(none)",
                                     "add-targets needs the domain of the run (see its log)");
          }
          return std::make_unique<mrtmp::deploy::AddTargets>(common, add_targets, add_wait);
        }
        if (domain_opt->count() > 0) run.domain = common.domain_id;
        run.robots_given = robots_opt->count() > 0;
        if (num_targets_opt->count() > 0) run.num_targets = num_targets;
        run.targets = SplitList(targets);
        run.agents = SplitList(agents);
        for (std::size_t i = 0; i < prefixes.size(); ++i) {
          const auto eq = prefixes[i].find('=');
          const std::string field = fmt::format("--launch-prefix[{}]", i);
          if (eq == std::string::npos || eq == 0) {
            throw mrtmp::ConfigError("command line", field, prefixes[i],
                                     "expected ROLE=COMMAND, e.g. r1='ip netns exec h2'");
          }
          std::vector<std::string> words;
          std::istringstream in(prefixes[i].substr(eq + 1));
          for (std::string w; in >> w;) words.push_back(w);
          if (words.empty())
            throw mrtmp::ConfigError("command line", field, prefixes[i], "the command is empty");
          run.launch_prefix[prefixes[i].substr(0, eq)] = words;
        }
        if (!deployment_file.empty()) {
          mrtmp::deploy::UseDeployment(mrtmp::deploy::LoadDeployment(deployment_file), run);
        }
        run.restart.clear();
        for (const auto& r : restart) {
          if (r != "none") run.restart.push_back(r);
        }
        if (run_reach) {
          // The agents' grasp families: what they may pick is what the oracle asks about.
          const auto grasps =
              run.grasps == "side" ? mrtmp::motion::GraspSet::kSide : mrtmp::motion::GraspSet::kAll;
          const bool closed_ik = run.ik == "closed";
          run.reach = [grasps, closed_ik](const mrtmp::Scene& s) {
            return ReachOf(s, grasps, closed_ik);
          };
        }
        return std::make_unique<mrtmp::deploy::Launcher>(common, run);
      });
}
