#include "mrtmp/deploy/launcher.h"

#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mrtmp/common/dds.h"
#include "mrtmp/common/domain_lock.h"
#include "mrtmp/common/logging.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/report.h"
#include "mrtmp/common/trace.h"
#include "mrtmp/deploy/restart_policy.h"
#include "mrtmp/deploy/supervisor.h"
#include "mrtmp/msg/topic_list.h"

#include "launcher_internal.h"

namespace mrtmp::deploy {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

Scene ResolveRunScene(const RunOptions& o) {
  Scene scene;
  if (!o.scene_file.empty()) {
    if (o.robots_given) {
      throw ConfigError(
          "command line", "--robots", std::to_string(o.clutter.robots),
          "applies to generated scenes; the scene file " + o.scene_file + " defines its robots");
    }
    if (o.clutter.cells > 0) {
      throw ConfigError(
          "command line", "--cells", std::to_string(o.clutter.cells),
          "applies to generated scenes; the scene file " + o.scene_file + " defines its tables");
    }
    std::vector<std::string> warnings;
    scene = LoadScene(o.scene_file, {}, &warnings);
    for (const auto& w : warnings) spdlog::warn("{}", w);
    if (o.num_targets) {
      if (*o.num_targets < 1 || *o.num_targets > static_cast<int>(scene.objects.size())) {
        throw ConfigError(
            "command line", "--num-targets", std::to_string(*o.num_targets),
            fmt::format("scene '{}' has {} objects", scene.name, scene.objects.size()));
      }
      // K distinct objects, drawn with the run's seed.
      std::vector<std::string> ids;
      for (const auto& obj : scene.objects) ids.push_back(obj.id);
      SeededRandom(o.clutter.seed).Shuffle(ids);
      ids.resize(*o.num_targets);
      scene.targets = ids;
    }
  } else {
    ClutterOptions c = o.clutter;
    // The default (2) shrinks for tiny scenes; an explicit count must fit.
    c.num_targets = o.num_targets ? *o.num_targets : std::min(c.num_targets, c.objects);
    if (c.num_targets < 1 || c.num_targets > c.objects) {
      throw ConfigError("command line", "--num-targets", std::to_string(c.num_targets),
                        fmt::format("must be between 1 and the number of objects ({})", c.objects));
    }
    scene = GenerateClutterScene(c);
  }
  if (!o.targets.empty()) SetTargets(scene, o.targets, "--targets");
  // A scene without safe regions (MoveIt scenes have none) gets one beside each robot.
  if (scene.safe_regions.empty()) {
    for (const auto& line : AddDefaultSafeRegions(scene)) spdlog::warn("{}", line);
  }
  // The world reads a copy of the scene in the run directory: references relative to the
  // original file become absolute so that they resolve the same.
  for (auto& r : scene.robots) {
    if (r.description.rfind("mrtmp://", 0) != 0)
      r.description = fs::absolute(r.description_path).string();
  }
  auto problems = ValidateScene(scene);
  for (auto& p : ValidateSceneForRun(scene)) problems.push_back(std::move(p));
  if (!problems.empty()) throw SceneError(std::move(problems));
  return scene;
}

void UseDeployment(Deployment d, RunOptions& o) {
  if (o.scene_file.empty() && !d.scene.empty()) o.scene_file = d.scene;
  const std::vector<std::string> placed = d.Agents();
  if (o.agents.empty()) {
    o.agents = placed;
  } else {
    for (const auto& a : o.agents) {
      if (std::find(placed.begin(), placed.end(), a) == placed.end()) {
        throw ConfigError("command line", "--agents", a,
                          fmt::format("the deployment {} places no agent of this robot", d.file));
      }
    }
  }
  if (!o.domain && d.domain) o.domain = d.domain;
  for (const auto& h : d.hosts) {
    if (h.exec.empty()) continue;
    for (const auto& role : h.roles) {
      const std::string key = role.rfind("agent ", 0) == 0 ? role.substr(6) : role;
      if (o.launch_prefix.count(key)) {
        throw ConfigError("command line", "--launch-prefix", key,
                          fmt::format("the deployment {} runs it on host {}", d.file, h.name));
      }
      o.launch_prefix[key] = h.exec;
    }
  }
  o.deployment = std::move(d);
}

Launcher::Launcher(const CommonOptions& common, RunOptions options)
    : common_(common), options_(std::move(options)), scene_(ResolveRunScene(options_)) {
  for (const auto& r : scene_.robots) agents_.push_back(r.id);
  if (!options_.agents.empty()) {
    for (std::size_t i = 0; i < options_.agents.size(); ++i) {
      const std::string& a = options_.agents[i];
      if (!scene_.FindRobot(a)) {
        // The agents are the deployment's unless --agents said otherwise.
        const bool placed = options_.deployment && options_.agents == options_.deployment->Agents();
        throw ConfigError(placed ? options_.deployment->file : "command line",
                          placed ? "hosts" : "--agents", placed ? "agent " + a : a,
                          fmt::format("scene '{}' has no such robot", scene_.name));
      }
      if (std::find(options_.agents.begin(), options_.agents.begin() + i, a) !=
          options_.agents.begin() + i) {
        throw ConfigError("command line", "--agents", a, "listed twice (one agent per robot)");
      }
    }
    agents_ = options_.agents;
  }
  for (const auto& [role, words] : options_.launch_prefix) {
    if (role != "world" && role != "allocator" && !scene_.FindRobot(role)) {
      throw ConfigError("command line", "--launch-prefix", role,
                        fmt::format("not world, allocator or a robot of scene '{}'", scene_.name));
    }
  }
  // Every role loads this profile; a broken one must stop the run before it starts. (A
  // deployment's is written and checked in Run, before anything starts.)
  if (!options_.deployment) {
    dds::CheckProfiles(common_.qos_profile, common_.topic_qos,
                       std::vector<std::string>(std::begin(topic::kAll), std::end(topic::kAll)));
  }
  if (options_.bin_dir.empty()) options_.bin_dir = ExecutableDir().string();
  for (const char* exe : {"mrtmp-world", "mrtmp-allocator", "mrtmp-agent"}) {
    const fs::path p = fs::path(options_.bin_dir) / exe;
    if (::access(p.c_str(), X_OK) != 0) {
      throw ConfigError("installation", exe, p.string(), "role executable not found beside mrtmp");
    }
  }
}

namespace {

// `spec` run under `prefix` (its words), e.g. ip netns exec h2 or ssh host2.
ChildSpec Prefixed(ChildSpec spec, const std::vector<std::string>& prefix) {
  if (prefix.empty()) return spec;
  std::vector<std::string> a(prefix.begin() + 1, prefix.end());
  a.push_back(spec.path);
  a.insert(a.end(), spec.args.begin(), spec.args.end());
  spec.path = prefix.front();
  // A bare command name is looked up on PATH, as a shell would.
  if (spec.path.find('/') == std::string::npos) {
    const char* path = std::getenv("PATH");
    std::istringstream dirs(path ? path : "/usr/bin:/bin");
    for (std::string d; std::getline(dirs, d, ':');) {
      const fs::path candidate = fs::path(d) / spec.path;
      if (!d.empty() && ::access(candidate.c_str(), X_OK) == 0) {
        spec.path = candidate.string();
        break;
      }
    }
  }
  spec.args = std::move(a);
  return spec;
}

// Runs a tool to its end through a Supervisor of its own (default signals, killed with the
// launcher, output behind a name prefix like a role's); returns its exit status, -1 when it
// could not be started.
int RunToEnd(const std::string& name, const std::string& path,
             const std::vector<std::string>& args) {
  Supervisor tool(std::cout);
  try {
    tool.Spawn({name, path, args});
  } catch (const std::runtime_error& e) {
    spdlog::error("{}", e.what());
    return -1;
  }
  while (tool.AnyRunning()) tool.Poll(100ms);
  return tool.children()[0].status();
}

// The DDS-Security directory of a run: `given` (the --security option) when it holds an
// identity for every role of the run, else completed or made by make-security.sh. Throws
// ConfigError when identities are missing and the CA keys to make them are not there.
std::string PrepareSecurity(const std::string& given, const std::string& run_dir,
                            const std::vector<std::string>& robots,
                            const std::vector<std::string>& agents) {
  const std::string dir = given.empty() ? run_dir + "/security" : given;
  std::vector<std::string> missing;
  std::vector<std::string> needed = {"world", "allocator"};
  for (const auto& a : agents) needed.push_back(dds::SecurityIdentity("agent", a));
  for (const auto& id : needed) {
    if (!fs::exists(fs::path(dir) / (id + ".pem"))) missing.push_back(id);
  }
  if (!given.empty() && missing.empty()) return fs::absolute(dir).string();
  if (!given.empty() && !fs::exists(fs::path(dir) / "ca" / "identity_ca.key")) {
    throw ConfigError(dir, "identity", missing.front(),
                      "no certificate here, and not the CA keys to make one (run "
                      "deploy/security/make-security.sh --robots ... where the CA is)");
  }
  const fs::path script = DataDir() / "security" / "make-security.sh";
  const std::vector<std::string> args = {"--robots", fmt::format("{}", fmt::join(robots, ",")),
                                         dir};
  spdlog::info("DDS-Security: {} {} {} {}", script.string(), args[0], args[1], args[2]);
  if (const int status = RunToEnd("security", script.string(), args); status != 0) {
    throw ConfigError(script.string(), "", dir,
                      fmt::format("could not make the DDS-Security material (exit status {}; "
                                  "see above)",
                                  status));
  }
  return fs::absolute(dir).string();
}

}  // namespace

// The run directory: made (or a new one in /tmp), the resolved scene written, and what an
// earlier run there left that this one would pick up (journals, traces) removed. Returns
// the scene file the world reads.
std::string Launcher::PrepareRunDirectory() {
  if (options_.run_dir.empty()) {
    std::string tmpl = (fs::temp_directory_path() / "mrtmp-run-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("cannot create a run directory in /tmp");
    options_.run_dir = tmpl;
  } else {
    std::error_code ec;
    fs::create_directories(options_.run_dir, ec);
    if (ec) throw ConfigError("command line", "--run-dir", options_.run_dir, ec.message());
  }
  if (options_.report_file.empty()) options_.report_file = options_.run_dir + "/report.json";

  std::string scene_path = options_.run_dir + "/scene.yaml";
  WriteFileAtomically(scene_path, SceneToYaml(scene_));
  // Journals belong to one run: those of an earlier run in this directory would be resumed.
  for (const char* j : {"world.journal", "allocator.journal"})
    fs::remove(options_.run_dir + "/" + j);
  // So are traces: a restarted role appends to its own.
  std::error_code list_error;
  for (const auto& entry : fs::directory_iterator(options_.run_dir, list_error)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("trace", 0) == 0 && entry.path().extension() == ".jsonl") {
      std::error_code ec;
      if (!fs::remove(entry.path(), ec) && ec)
        throw ConfigError(entry.path().string(), "", "",
                          "an old trace cannot be removed: " + ec.message());
    }
  }
  return scene_path;
}

int Launcher::Run(StopSignal& stop) {
  nlohmann::json reach;
  if (options_.reach) {
    reach = options_.reach(scene_);
    for (const auto& [t, v] : reach.items()) {
      spdlog::info("reach {}: {}{}", t, v.value("feasible", false) ? "oracle-feasible" : "infeasible",
                   v.value("feasible", false) ? "" : ": " + v.value("reason", std::string()));
    }
  }
  // Domain: the one given, else a free one held for the whole run.
  std::optional<DomainLock> lock;
  if (options_.domain) {
    common_.domain_id = *options_.domain;
  } else {
    lock.emplace(DomainLock::Acquire());
    common_.domain_id = lock->id();
  }
  const std::string scene_path = PrepareRunDirectory();
  RunState run(options_.restart);
  if (options_.deployment) {
    // Every role loads the multi-host profile, its discovery server on its host.
    common_.qos_profile = options_.run_dir + "/multihost.xml";
    WriteFileAtomically(common_.qos_profile, MultihostProfile(*options_.deployment));
    dds::CheckProfiles(common_.qos_profile, common_.topic_qos,
                       std::vector<std::string>(std::begin(topic::kAll), std::end(topic::kAll)));
  }
  std::vector<std::string> robot_ids;
  for (const auto& r : scene_.robots) robot_ids.push_back(r.id);
  if (options_.secure || !common_.security_dir.empty()) {
    common_.security_dir =
        PrepareSecurity(common_.security_dir, options_.run_dir, robot_ids, agents_);
    spdlog::info("DDS-Security on: every role authenticates with its certificate in {}",
                 common_.security_dir);
  }
  spdlog::info("scene '{}': {} objects, robots {}, targets {}; agents launched here: {}",
               scene_.name, scene_.objects.size(), fmt::join(robot_ids, ","),
               fmt::join(scene_.targets, ","), fmt::join(agents_, ","));
  if (scene_.tables.size() > 1) {
    std::vector<std::string> cells;
    for (const auto& t : scene_.tables) {
      std::vector<std::string> at;
      for (const auto& r : scene_.robots) {
        if (scene_.CellOf(r) == t.id) at.push_back(r.id);
      }
      cells.push_back(fmt::format("{} ({})", t.id, fmt::join(at, ",")));
    }
    spdlog::info("{} work cells: {}", cells.size(), fmt::join(cells, ", "));
  }
  spdlog::info("domain {}, run directory {}", common_.domain_id, options_.run_dir);

  run.progress.Enable(options_.progress == "on" ||
                      (options_.progress == "auto" && ::isatty(STDOUT_FILENO)));
  StartRoles(run, scene_path);
  Supervise(run, stop);
  nlohmann::json report = FinishReport(run, reach);
  const bool written = WriteReport(options_.report_file, report);
  PrintTable(report, std::cout);
  if (!written) {
    // The table above is all that is left of the run: it must not pass for a good one.
    spdlog::error("run {}, but its report could not be written to {}",
                  run.success ? "succeeded" : "failed", options_.report_file);
    return run.code != kExitOk ? run.code : kExitFailure;
  }
  if (run.code != kExitOk) {
    spdlog::warn("run interrupted; report: {}", options_.report_file);
    return run.code;
  }
  if (run.success) {
    spdlog::info("run succeeded: {}", run.summary);
  } else {
    spdlog::error("run failed: {}", run.summary);
  }
  spdlog::info("report: {}", options_.report_file);
  if (report.contains("trace"))
    spdlog::info("trace: {} ({} events); to see the run: mrtmp view {}",
                 report["trace"]["file"].get<std::string>(), report["trace"]["events"].get<int>(),
                 report["trace"]["file"].get<std::string>());
  return run.success ? kExitOk : kExitFailure;
}

// The discovery server (with a deployment), the world, the allocator and the agents
// launched here, each with its report and trace file.
void Launcher::StartRoles(RunState& run, const std::string& scene_path) {
  run.common_args = {"--domain",    std::to_string(common_.domain_id),
                     "--qos",       common_.qos_profile,
                     "--topic-qos", common_.topic_qos,
                     "--log-level", common_.log_level};
  if (!common_.security_dir.empty()) {
    run.common_args.push_back("--security");
    run.common_args.push_back(common_.security_dir);
  }
  auto args = [&](std::vector<std::string> own, const std::string& report) {
    std::vector<std::string> a = run.common_args;
    a.push_back("--report");
    a.push_back(report);
    a.insert(a.end(), own.begin(), own.end());
    return a;
  };
  const fs::path bin(options_.bin_dir);
  if (options_.deployment) {
    const Deployment& d = *options_.deployment;
    const DeploymentHost& host = d.Host(d.discovery_host);
    std::vector<std::string> words = DiscoveryServerCommand(d);
    spdlog::info("deployment {}: discovery server on host {} at {}:{}", d.file, host.name,
                 host.address, d.discovery_port);
    run.discovery.Spawn(Prefixed(
        ChildSpec{"discovery", words.front(), {words.begin() + 1, words.end()}}, host.exec));
  }
  run.supervisor.set_line_hook(
      [&progress = run.progress](std::size_t, const std::string& line) { progress.Saw(line); });
  auto start = [&](const std::string& name, const std::string& role, const std::string& robot,
                   const std::string& exe, std::vector<std::string> own) {
    const std::string file = robot.empty() ? role : role + "-" + robot;
    Started s{name, role, robot, options_.run_dir + "/" + file + ".json"};
    // A role writes its report as it exits: one killed would leave an earlier run's behind.
    if (std::error_code ec; !fs::remove(s.report, ec) && ec)
      throw ConfigError(s.report, "", "", "an old report cannot be removed: " + ec.message());
    if (options_.trace) {
      run.traces.push_back(options_.run_dir + "/trace-" + file + ".jsonl");
      own.push_back("--trace");
      own.push_back(run.traces.back());
    }
    ChildSpec spec{name, (bin / exe).string(), args(std::move(own), s.report)};
    // Another host or network namespace: the role runs under the given command.
    auto prefix = options_.launch_prefix.find(robot.empty() ? role : robot);
    if (prefix != options_.launch_prefix.end()) spec = Prefixed(std::move(spec), prefix->second);
    s.index = run.supervisor.Spawn(spec);
    run.started.push_back(s);
  };
  // Journals let a restarted world or allocator go on where the dead one stood.
  start("world", "world", "", "mrtmp-world",
        {"--scene", scene_path, "--time-scale", fmt::format("{}", options_.time_scale), "--journal",
         options_.run_dir + "/world.journal"});
  std::vector<std::string> allocator_args = {
      "--agent-wait",      fmt::format("{}", options_.agent_wait),
      "--ack-timeout",     fmt::format("{}", options_.ack_timeout),
      "--bid-timeout",     fmt::format("{}", options_.bid_timeout),
      "--allocation",      options_.allocation,
      "--double-counting", options_.double_counting};
  if (options_.split_subtasks) allocator_args.push_back("--split-subtasks");
  allocator_args.push_back("--journal");
  allocator_args.push_back(options_.run_dir + "/allocator.journal");
  start("allocator", "allocator", "", "mrtmp-allocator", allocator_args);
  for (const auto& id : agents_)
    start("agent " + id, "agent", id, "mrtmp-agent",
          {"--robot", id, "--worker-timeout", fmt::format("{}", options_.worker_timeout),
           "--grasps", options_.grasps, "--checker", options_.checker, "--corner-deviation",
           fmt::format("{}", options_.corner_deviation), "--ik", options_.ik});
  for (const auto& r : scene_.robots) {
    if (std::find(agents_.begin(), agents_.end(), r.id) == agents_.end()) {
      spdlog::info("robot {} has no agent here; start one with: {} {} --robot {}", r.id,
                   (bin / "mrtmp-agent").string(), fmt::join(run.common_args, " "), r.id);
    }
  }

  run.t0 = std::chrono::steady_clock::now();
}

// Until every role has ended: restarts what dies during the run where the policy says so
// (an agent's targets go to the others, and it comes back with a new epoch if restarted;
// the allocator and the world go on from their journals), and stops the run on a fault
// it cannot survive, a signal or the timeout.
void Launcher::Supervise(RunState& run, StopSignal& stop) {
  const auto t0 = run.t0;
  Supervisor& supervisor = run.supervisor;
  const auto timeout = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.timeout));
  auto& allocator_done = run.allocator_done;
  auto& faults = run.faults;
  auto& started = run.started;
  auto& summary = run.summary;
  RestartPolicy& policy = run.policy;
  Supervisor& discovery = run.discovery;
  bool& success = run.success;
  int& code = run.code;
  struct Restart {
    std::size_t started_index;
    std::chrono::steady_clock::time_point due;
    std::size_t fault;  // index into `faults`
  };
  std::vector<Restart> restarts_due;
  // Once the launcher stops the run, nothing is restarted any more.
  bool stopping = false;
  const auto cancel = [&](const Restart& r) { faults[r.fault]["restart_cancelled"] = true; };
  const auto stop_all = [&] {
    stopping = true;
    for (const Restart& r : restarts_due) cancel(r);
    restarts_due.clear();
    supervisor.StopAll(5000ms);
  };
  const auto stop_with = [&](std::string why) {
    summary = std::move(why);
    spdlog::error("{}: stopping the run", summary);
    stop_all();
  };
  const auto started_of = [&](std::size_t child) -> std::size_t {
    for (std::size_t k = 0; k < started.size(); ++k) {
      if (started[k].index == child) return k;
    }
    return started.size();
  };
  while (supervisor.AnyRunning() || !restarts_due.empty()) {
    run.progress.Draw(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                      scene_.targets.size());
    const auto polled_at = std::chrono::steady_clock::now();
    for (auto it = restarts_due.begin(); it != restarts_due.end();) {
      if (allocator_done || stop.stop_requested() || stopping) {
        cancel(*it);
        it = restarts_due.erase(it);
        continue;
      }
      if (it->due > polled_at) {
        ++it;
        continue;
      }
      Started& s = started[it->started_index];
      nlohmann::json& fault = faults[it->fault];
      const ChildSpec spec = supervisor.children()[s.index].spec;
      it = restarts_due.erase(it);
      try {
        s.index = supervisor.Spawn(spec);
      } catch (const std::runtime_error& e) {  // fork or exec failed: lost for good
        fault["restart_error"] = e.what();
        if (s.role == "agent") {
          spdlog::error("{} could not be restarted ({}); the run goes on without it", spec.name,
                        e.what());
        } else if (summary.empty()) {
          stop_with(fmt::format("{} could not be restarted: {}", spec.name, e.what()));
          break;  // stop_all emptied restarts_due
        }
        continue;
      }
      spdlog::warn("{}: restarted (restart {})", spec.name, policy.restarts(s.name));
      fault["restarted_at_s"] = std::chrono::duration<double>(polled_at - t0).count();
    }
    for (std::size_t i : supervisor.Poll(100ms)) {
      const Child& c = supervisor.children()[i];
      const std::size_t k = started_of(i);
      if (k == started.size()) continue;
      const Started& s = started[k];
      const bool during = !allocator_done && !stop.stop_requested() && !stopping;
      const RestartPolicy::Decision d =
          during ? policy.OnDeath(s.name, s.role, c.term_signal != 0, c.status())
                 : RestartPolicy::Decision{};
      if (d.verdict != RestartPolicy::Verdict::kNotAFault) {
        nlohmann::json f = {{"process", c.spec.name},
                            {"pid", c.pid},
                            {"status", c.status()},
                            {"at_s", std::chrono::duration<double>(c.ended - t0).count()}};
        if (d.verdict == RestartPolicy::Verdict::kRestart) {
          restarts_due.push_back(
              {k,
               std::chrono::steady_clock::now() +
                   std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(d.delay_s)),
               faults.size()});
          f["restart"] = d.restart;
          spdlog::warn("{} exited with status {}; restarting it in {} s", c.spec.name, c.status(),
                       d.delay_s);
          faults.push_back(std::move(f));
          continue;
        }
        faults.push_back(std::move(f));
        if (d.verdict == RestartPolicy::Verdict::kGoOnWithout) {
          spdlog::warn("{} exited with status {}; the run goes on without it", c.spec.name,
                       c.status());
          continue;
        }
      }
      if (s.role == "allocator") {
        allocator_done = std::chrono::steady_clock::now();
        success = c.status() == 0;
        if (!success && summary.empty())
          summary = fmt::format("the allocator exited with status {}", c.status());
      } else if (c.status() != 0 && !allocator_done && !stop.stop_requested() && summary.empty()) {
        stop_with(fmt::format("{} exited with status {} before the run finished", c.spec.name,
                              c.status()));
      }
    }
    discovery.Poll(0ms);  // its output, and whether it still runs
    if (options_.deployment && !discovery.AnyRunning() && !allocator_done && summary.empty()) {
      stop_with(fmt::format("the discovery server exited with status {}",
                            discovery.children().front().status()));
    }
    if (stop.stop_requested()) {
      spdlog::info("stopping every role");
      stop_all();
      summary = fmt::format("interrupted by signal {}", stop.signal_number());
      code = 128 + stop.signal_number();
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - t0 > timeout && summary.empty()) {
      summary = fmt::format("the run did not finish within {} s", options_.timeout);
      spdlog::error("{}: stopping every role", summary);
      stop_all();
    }
    // Once the allocator has ended the run, the others have a few seconds to follow.
    if (allocator_done && now - *allocator_done > 10s && supervisor.AnyRunning()) {
      spdlog::warn("roles still running 10 s after the run ended: stopping them");
      stop_all();
    }
  }
  run.progress.Clear();
  run.discovery.StopAll(2000ms);
}

}  // namespace mrtmp::deploy
