// mrtmp-fault: fault injection through the launcher. Each scenario starts a whole run
// (`mrtmp run`), injects its fault into one role's process at a given moment of the run,
// watches the logs for when it was noticed and when the run recovered, and checks the
// outcome from the run's report: every target picked, no object lost, no target grasped
// by two robots, no collision. Prints one table row per scenario and exits non-zero when
// any scenario fails a check.
//
// It starts DDS processes: run it in a private network namespace,
//   deploy/run-isolated.sh build/bin/mrtmp-fault [--scenarios agent-kill,agent-hang]
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "../system/netns_hosts.h"
#include "mrtmp/common/domain_lock.h"
#include "mrtmp/common/logging.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/process.h"
#include "mrtmp/deploy/supervisor.h"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using mrtmp::test::Hosts;
using mrtmp::test::Sh;

struct Scenario {
  std::string name;
  std::string description;
  std::string executable;  // the process the fault hits: mrtmp-agent, mrtmp-allocator
  std::string robot;       // for an agent: whose
  // SIGKILL; SIGSTOP (SIGCONT after `pause_s`); SIGUSR1, which makes an agent hang while
  // its participant stays alive, or SIGRTMIN+1, which hangs only its worker thread (SIGUSR2
  // after `pause_s`; 0: never).
  int signal = SIGKILL;
  double pause_s = 0;
  std::vector<std::string> run_args;  // beside the common ones
  std::string detected;               // log line that says the fault was noticed
  std::string recovered;              // log line that says the run recovered; empty: a
                                      // newer allocation than the one before the fault
  // Network faults: the roles on hosts of their own (network namespaces joined by a
  // bridge, UDP, discovery server); r1's link is cut for `pause_s` ("partition"), its
  // outgoing UDP alone dropped for `pause_s` ("oneway", nftables: the others lose r1 before
  // r1 loses them), or shaped for the whole run ("slow": tbf; "lossy": nftables drops
  // 10 % of its UDP).
  std::string link;
  bool expect_detection = true;  // false: the fault may pass unnoticed (shorter than a lease)
  double detect_within_s = 2.0;  // the fault must be noticed this soon

  // The fault comes during r1's motion-th motion ("carrying out"): 2 when objects it moved
  // must be part of the world its restarted agent rebuilds.
  int motion = 1;
  bool rejoins = false;  // the restarted agent must have the whole scene again

  // What ends a SIGSTOP or a SIGUSR1 hang after `pause_s`.
  int resume_signal() const { return signal == SIGSTOP ? SIGCONT : SIGUSR2; }
};

const std::string kAgentGone = "\\[allocator\\] agent r1 is gone";

// clang-format off
const std::vector<Scenario> kScenarios = {
    {"agent-kill", "agent r1 SIGKILLed while its arm moves; r2 takes its target",
     "mrtmp-agent", "r1", SIGKILL, 0, {}, kAgentGone, "", "", true},
    {"agent-kill-restart", "agent r1 SIGKILLed during its second motion (a blocker moved already), restarted by the launcher: it rebuilds the scene and rejoins",
     "mrtmp-agent", "r1", SIGKILL, 0, {"--restart", "agents,allocator,world"}, kAgentGone, "", "", true, 2.0, 2, true},
    {"agent-hang", "agent r1 stopped (SIGSTOP) for 4 s while its arm moves, then continued",
     "mrtmp-agent", "r1", SIGSTOP, 4.0, {}, kAgentGone, "", "", true},
    {"agent-stall", "agent r1 hangs (SIGUSR1: alive to DDS, no progress) for 9 s while its arm moves, then goes on",
     "mrtmp-agent", "r1", SIGUSR1, 9.0, {}, "\\[allocator\\] agent r1 is hung", "", "", true, 7.0},
    {"worker-stall", "agent r1's worker thread hangs (SIGRTMIN+1) while its arm moves; its coordination loop goes on; it aborts itself after --worker-timeout 4 s and is restarted",
     "mrtmp-agent", "r1", SIGRTMIN + 1, 0, {"--worker-timeout", "4", "--restart", "agents,allocator,world"},
     "\\[agent r1\\] .*the worker thread has shown no progress", "", "", true, 8.0},
    {"allocator-kill", "the allocator SIGKILLed while r1's arm moves; restarted, it goes on from its journal",
     "mrtmp-allocator", "", SIGKILL, 0, {}, "\\[agent r\\d\\] the allocator is gone",
     "\\[allocator\\] resumed from journal", "", true},
    {"world-kill", "the world SIGKILLed while r1's arm moves; restarted, it goes on from its journal",
     "mrtmp-world", "", SIGKILL, 0, {}, "\\[agent r\\d\\] the world (is gone|restarted before its loss was noticed)",
     "\\[world\\] resumed from journal", "", true},
    {"partition-short", "hosts in namespaces; r1's link down for 0.5 s (less than the lease)",
     "", "r1", 0, 0.5, {}, kAgentGone, "", "partition", false},
    {"partition-long", "hosts in namespaces; r1's link down for 4 s (longer than the lease)",
     "", "r1", 0, 4.0, {}, kAgentGone, "", "partition", true},
    {"partition-oneway", "hosts in namespaces; r1's outgoing UDP dropped for 4 s (nftables): the others lose r1 first, then r1, unanswered by the discovery server, loses them",
     "", "r1", 0, 4.0, {}, kAgentGone, "", "oneway", true},
    {"slow-link", "hosts in namespaces; r1's link shaped to 1 Mbit/s (tbf) for the whole run",
     "", "r1", 0, 0, {}, kAgentGone, "", "slow", false},
    {"lossy-link", "hosts in namespaces; 10 % of r1's incoming UDP dropped (nftables)",
     "", "r1", 0, 0, {}, kAgentGone, "", "lossy", false},
};
// clang-format on

struct Options {
  std::vector<std::string> scenarios;
  std::string scene = "tests/system/scenes/middle_pair.yaml";
  std::string out_dir;
  std::string json_file;
  std::string mrtmp;
  double time_scale = 4.0;
  double timeout = 150;
  double slack = 1.0;  // multiplies every detection limit
};

struct Row {
  std::string name;
  double injected_s = -1, detected_s = -1, recovered_s = -1;
  int picked = 0, total = 0, lost = 0, double_picks = 0, collisions = -1;
  int exit_status = -1;
  std::vector<std::string> problems;
};

Row RunScenario(const Scenario& sc, const Options& o, const std::string& dir) {
  Row row;
  row.name = sc.name;
  const mrtmp::DomainLock domain = mrtmp::DomainLock::Acquire();
  const std::string d = std::to_string(domain.id());
  std::vector<std::string> args = {"run",
                                   "--domain",
                                   d,
                                   "--run-dir",
                                   dir,
                                   "--scene",
                                   o.scene,
                                   "--time-scale",
                                   fmt::format("{}", o.time_scale),
                                   "--timeout",
                                   fmt::format("{}", o.timeout),
                                   // As every scenario is laid out: one target per robot
                                   // (the paper's rule gives both targets of middle_pair to
                                   // the first robot), and side grasps, so that the fault
                                   // hits r1 moving a blocker (from above it would take its
                                   // target at once, and a target in the hand of an agent
                                   // that dies is not allocated again: see
                                   // docs/known_problems.md).
                                   "--double-counting",
                                   "set",
                                   "--grasps",
                                   "side"};
  args.insert(args.end(), sc.run_args.begin(), sc.run_args.end());
  std::ostringstream log;
  // Host 1: the world, the allocator and the discovery server; host 2: r1; host 3: r2.
  std::unique_ptr<Hosts> hosts;
  if (!sc.link.empty()) {
    hosts = std::make_unique<Hosts>(3);
    std::ofstream(dir + "/hosts.yaml") << mrtmp::test::DeploymentYaml(
        *hosts, {{"h1", "world, allocator"}, {"h2", "agent r1"}, {"h3", "agent r2"}});
    args.insert(args.end(), {"--deployment", dir + "/hosts.yaml"});
    if (sc.link == "slow") {
      Sh(hosts->Exec(2) + " tc qdisc add dev eth0 root tbf rate 1mbit burst 16kb latency 100ms");
    } else if (sc.link == "lossy") {
      Sh(hosts->Exec(2) + " nft add table inet chaos && " + hosts->Exec(2) +
         " nft add chain inet chaos input '{ type filter hook input priority 0; }' && " +
         hosts->Exec(2) +
         " nft add rule inet chaos input meta l4proto udp numgen random mod 100 '<' 10 drop");
    }
  }
  mrtmp::deploy::Supervisor supervisor(log);
  const auto t0 = Clock::now();
  const auto since = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  supervisor.Spawn({"run", o.mrtmp, args});
  // The fault comes while r1's arm moves.
  const std::regex trigger("\\[agent r1\\] .*: carrying out ");
  const std::regex rebuilt("\\[agent r1\\] have the whole scene");
  int motions = 0, rebuilds = 0;
  // A restarted process must not take its dead predecessor's participant id, and with it
  // the shared-memory port its peers go on writing into (ParticipantIdLock): the ids each
  // process had, in the order of its incarnations. An agent's first participant, which
  // only reads the scene and leaves cleanly within a second, frees its id for anyone.
  const std::regex participant_id(
      "\\[([^\\]]+)\\] DDS participant id (\\d+) on domain \\d+ \\((.*)\\)");
  std::map<std::string, std::vector<int>> ids_of;
  bool id_refused = false;
  const std::regex gone(sc.detected);
  const std::optional<std::regex> recovered =
      sc.recovered.empty() ? std::nullopt : std::optional<std::regex>(sc.recovered);
  const std::regex allocation("\\[allocator\\] round \\d+: allocation (\\d+) ");
  std::size_t scanned = 0;
  int newest_allocation = 0, allocation_at_injection = -1;
  std::optional<pid_t> stopped;
  bool resume_due = false, heal_due = false;
  Clock::time_point resume_at;
  std::string pending;
  const auto heal = [&] {
    if (sc.link == "partition") {
      hosts->Link(2, true);
    } else {
      Sh(hosts->Exec(2) + " nft delete table inet oneway");
    }
    heal_due = false;
  };
  while (supervisor.AnyRunning()) {
    supervisor.Poll(std::chrono::milliseconds(50));
    const std::string text = log.str();
    pending += text.substr(scanned);
    scanned = text.size();
    std::size_t nl;
    while ((nl = pending.find('\n')) != std::string::npos) {
      const std::string line = pending.substr(0, nl);
      pending.erase(0, nl + 1);
      std::smatch m;
      if (std::regex_search(line, m, allocation)) newest_allocation = std::stoi(m[1]);
      rebuilds += std::regex_search(line, rebuilt);
      if (std::regex_search(line, m, participant_id) && !m[3].str().ends_with(" (scene)"))
        ids_of[m[1]].push_back(std::stoi(m[2]));
      id_refused = id_refused || line.find("no participant id of its own") != std::string::npos;
      // The fault's moment: r1's motion-th motion (a cut link: its first).
      const bool due = std::regex_search(line, trigger) && ++motions >= sc.motion;
      const bool cut = sc.link == "partition" || sc.link == "oneway";
      if (row.injected_s < 0 && !sc.link.empty() && !cut) {
        row.injected_s = 0;  // shaped from the start; nothing to recover from
      }
      if (row.injected_s < 0 && cut && due) {
        ::usleep(300 * 1000);
        if (sc.link == "partition") {
          hosts->Link(2, false);
        } else {
          Sh(hosts->Exec(2) + " nft add table inet oneway && " + hosts->Exec(2) +
             " nft add chain inet oneway output '{ type filter hook output priority 0; }' && " +
             hosts->Exec(2) + " nft add rule inet oneway output meta l4proto udp drop");
        }
        row.injected_s = since();
        allocation_at_injection = newest_allocation;
        heal_due = true;
        resume_at = Clock::now() + std::chrono::milliseconds(static_cast<int>(sc.pause_s * 1000));
      }
      if (row.injected_s < 0 && sc.link.empty() && due) {
        // Mid-motion: the command is out and the arm moving.
        ::usleep(300 * 1000);
        std::vector<std::vector<std::string>> runs = {{"--domain", d}};
        if (!sc.robot.empty()) runs.push_back({"--robot", sc.robot});
        for (pid_t pid : mrtmp::deploy::FindProcesses(runs, sc.executable)) {
          ::kill(pid, sc.signal);
          row.injected_s = since();
          allocation_at_injection = newest_allocation;
          if (sc.signal != SIGKILL && sc.pause_s > 0) {
            stopped = pid;
            resume_due = true;
            resume_at =
                Clock::now() + std::chrono::milliseconds(static_cast<int>(sc.pause_s * 1000));
          }
          break;
        }
      }
      if (row.injected_s >= 0 && row.detected_s < 0 && std::regex_search(line, gone))
        row.detected_s = since() - row.injected_s;
      if (row.injected_s >= 0 && row.recovered_s < 0 &&
          (recovered ? std::regex_search(line, *recovered)
                     : allocation_at_injection >= 0 && newest_allocation > allocation_at_injection))
        row.recovered_s = since() - row.injected_s;
    }
    if (stopped && resume_due && Clock::now() >= resume_at) {
      ::kill(*stopped, sc.resume_signal());
      resume_due = false;
    }
    if (heal_due && Clock::now() >= resume_at) heal();
  }
  if (heal_due) heal();
  if (stopped && resume_due) ::kill(*stopped, sc.resume_signal());
  row.exit_status = supervisor.children()[0].status();
  std::ofstream(dir + "/run.log") << log.str();

  if (row.injected_s < 0) row.problems.push_back("the fault was never injected");
  if (sc.rejoins && rebuilds < 2)
    row.problems.push_back("the restarted agent never had the whole scene again");
  for (const auto& [process, ids] : ids_of) {
    for (std::size_t i = 1; i < ids.size(); ++i) {
      if (std::find(ids.begin(), ids.begin() + i, ids[i]) != ids.begin() + i)
        row.problems.push_back(fmt::format(
            "restarted {} took its dead predecessor's participant id {}", process, ids[i]));
    }
  }
  if (id_refused) row.problems.push_back("a process got no participant id of its own");
  if (sc.expect_detection) {
    if (row.detected_s < 0) row.problems.push_back("the loss was never noticed");
    if (row.detected_s > sc.detect_within_s * o.slack) {
      row.problems.push_back(fmt::format("noticed later than {} s", sc.detect_within_s * o.slack));
    }
    if (row.recovered_s < 0) row.problems.push_back("no recovery after the fault");
  }
  json report;
  try {
    std::ifstream in(dir + "/report.json");
    report = json::parse(in);
  } catch (const std::exception& e) {
    row.problems.push_back(std::string("no report: ") + e.what());
    return row;
  }
  row.picked = report.value("targets_picked", 0);
  row.total = report.value("targets_total", 0);
  row.collisions = report.value("collisions", -1);
  const json* world = nullptr;
  for (const auto& p : report["processes"]) {
    if (p.value("role", "") == "world" && p.contains("report")) world = &p["report"];
  }
  std::set<std::string> targets;
  for (const auto& t : report["scene"]["targets"]) targets.insert(t.get<std::string>());
  if (world) {
    for (const auto& [id, ob] : (*world)["objects"].items()) row.lost += ob["status"] == "fallen";
    std::map<std::string, std::set<std::string>> grasped_by;
    for (const auto& g : (*world)["grasps"]) {
      if (targets.count(g["object"].get<std::string>()))
        grasped_by[g["object"].get<std::string>()].insert(g["robot"].get<std::string>());
    }
    for (const auto& [t, robots] : grasped_by) row.double_picks += robots.size() > 1;
  } else {
    row.problems.push_back("no world report");
  }
  // Only the process the fault hit may die: a role that died of anything else is a crash
  // the run happened to survive (a restart from its journal), not a recovery.
  const std::string hit = sc.executable == "mrtmp-agent"       ? "agent " + sc.robot
                          : sc.executable == "mrtmp-allocator" ? "allocator"
                          : sc.executable == "mrtmp-world"     ? "world"
                                                               : "";
  for (const auto& f : report["faults"]) {
    const std::string process = f.value("process", "");
    if (process != hit) {
      row.problems.push_back(fmt::format("{} died (status {}) though the fault hit {}", process,
                                         f.value("status", -1), hit.empty() ? "the network" : hit));
    }
  }
  if (row.exit_status != 0) row.problems.push_back(fmt::format("exit status {}", row.exit_status));
  if (row.picked != row.total || row.total == 0) row.problems.push_back("not every target picked");
  if (row.lost) row.problems.push_back("objects lost");
  if (row.double_picks) row.problems.push_back("double picks");
  if (row.collisions != 0) row.problems.push_back("collisions");
  return row;
}

// The run's last warnings and errors, for a failure read where the logs are not at hand
// (a CI machine's).
void PrintWarnings(const std::string& run_log) {
  std::ifstream in(run_log);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (line.find(" warning [") != std::string::npos ||
        line.find(" error [") != std::string::npos || line.find("failed") != std::string::npos)
      lines.push_back(line);
  }
  const std::size_t from = lines.size() > 40 ? lines.size() - 40 : 0;
  std::cerr << fmt::format("  its last {} warnings, errors and failures:\n", lines.size() - from);
  for (std::size_t i = from; i < lines.size(); ++i) std::cerr << "  " << lines[i] << "\n";
}

std::string Seconds(double s) { return s < 0 ? "-" : fmt::format("{:.2f}", s); }

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"mrtmp-fault: fault injection through the launcher, one table row per scenario"};
  std::vector<std::string> names;
  for (const auto& s : kScenarios) names.push_back(s.name);
  o.scenarios = names;
  app.add_option("--scenarios", o.scenarios, "scenarios to run")
      ->delimiter(',')
      ->check(CLI::IsMember(names))
      ->capture_default_str();
  app.add_option("--scene", o.scene, "scene of every run (relative to the source tree)")
      ->capture_default_str();
  app.add_option("--time-scale", o.time_scale, "the world's time scale")->capture_default_str();
  app.add_option("--timeout", o.timeout, "seconds one run may take")->capture_default_str();
  app.add_option("--slack", o.slack,
                 "multiplies every scenario's detection limit (for roles built with a sanitizer, "
                 "which run several times slower)")
      ->check(CLI::Range(1.0, 100.0))
      ->capture_default_str();
  app.add_option("--out", o.out_dir, "directory for the runs (default: a new one in /tmp)");
  app.add_option("--json", o.json_file, "also write the table here");
  app.add_option("--mrtmp", o.mrtmp, "the mrtmp launcher (default: beside this one)");
  CLI11_PARSE(app, argc, argv);
  mrtmp::InitLogging("fault", "fault", "info");
  const fs::path self = fs::canonical("/proc/self/exe");
  if (o.mrtmp.empty()) o.mrtmp = (self.parent_path() / "mrtmp").string();
  if (!fs::path(o.scene).is_absolute()) {
    o.scene = (fs::path(MRTMP_SOURCE_DIR) / o.scene).string();
  }
  if (!fs::exists(o.scene)) {
    std::cerr << "mrtmp-fault: --scene " << o.scene << ": no such file\n";
    return 2;
  }
  if (o.out_dir.empty()) {
    std::string tmpl = (fs::temp_directory_path() / "mrtmp-fault-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) return 1;
    o.out_dir = tmpl;
  }
  std::vector<Row> rows;
  for (const auto& sc : kScenarios) {
    if (std::find(o.scenarios.begin(), o.scenarios.end(), sc.name) == o.scenarios.end()) continue;
    const std::string dir = o.out_dir + "/" + sc.name;
    fs::create_directories(dir);
    std::cerr << fmt::format("{}: {} ...\n", sc.name, sc.description);
    rows.push_back(RunScenario(sc, o, dir));
    std::cerr << fmt::format("{}: {} (logs in {})\n", sc.name,
                             rows.back().problems.empty() ? "ok" : "FAILED", dir);
    if (!rows.back().problems.empty()) PrintWarnings(dir + "/run.log");
  }
  std::cout << fmt::format("{:<20} {:>11} {:>11} {:>12} {:>8} {:>6} {:>7} {:>10}  {}\n", "fault",
                           "injected s", "detected s", "recovered s", "picked", "lost", "double",
                           "collisions", "verdict");
  bool ok = true;
  json out = json::array();
  for (const auto& r : rows) {
    ok = ok && r.problems.empty();
    std::string verdict = "ok";
    if (!r.problems.empty()) {
      verdict = "FAILED:";
      for (const auto& p : r.problems) verdict += " " + p + ";";
    }
    std::cout << fmt::format("{:<20} {:>11} {:>11} {:>12} {:>8} {:>6} {:>7} {:>10}  {}\n", r.name,
                             Seconds(r.injected_s), Seconds(r.detected_s), Seconds(r.recovered_s),
                             fmt::format("{}/{}", r.picked, r.total), r.lost, r.double_picks,
                             r.collisions, verdict);
    out.push_back({{"fault", r.name},
                   {"injected_s", r.injected_s},
                   {"detected_after_s", r.detected_s},
                   {"recovered_after_s", r.recovered_s},
                   {"targets_picked", r.picked},
                   {"targets_total", r.total},
                   {"objects_lost", r.lost},
                   {"double_picks", r.double_picks},
                   {"collisions", r.collisions},
                   {"problems", r.problems}});
  }
  if (!o.json_file.empty()) std::ofstream(o.json_file) << out.dump(2) << "\n";
  return ok ? 0 : 1;
}
