// `mrtmp run` end to end: real processes talking over real DDS.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "mrtmp/common/scene.h"
#include "mrtmp/common/trace.h"
#include "test_support.h"

namespace mrtmp::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

// Runs longer than `run_limit` are stopped by the launcher and fail the test. The limits
// only catch a run that hangs: they are two to four times what a run takes here beside
// another test, because the world's simulation, most of a run's CPU, slows down with the
// machine's load (speed is measured by the benchmarks, tests/bench).
std::vector<std::string> LauncherArgs(const DomainLock& domain, const std::string& dir,
                                 std::vector<std::string> extra,
                                 std::chrono::seconds run_limit = 150s) {
  std::vector<std::string> args = test::RunArgs(domain, dir, run_limit);
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

TEST(LauncherTest, TwoAgentsReceiveTheSceneAndTheTargets) {
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  const Outcome out =
      RunCommand(Bin("mrtmp"), LauncherArgs(domain, dir, {"--objects", "16", "--seed", "3"}));
  ASSERT_EQ(out.status, 0) << out.output;
  const json run = ReadJson(dir + "/report.json");
  EXPECT_EQ(run.at("scene").at("objects"), 16);
  EXPECT_EQ(run.at("domain"), domain.id());
  ExpectHealthyRun(run, {"r1", "r2"});
  // The logs are streamed with a prefix per process, and every line names its role.
  EXPECT_NE(out.output.find("agent r1  | "), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("[agent r2] have the whole scene: 16 objects"), std::string::npos);
  EXPECT_NE(out.output.find("run succeeded"), std::string::npos);
  // Not a terminal: plain lines, no progress line drawn over them.
  EXPECT_EQ(out.output.find("\033["), std::string::npos);
  EXPECT_EQ(out.output.find("[mrtmp] "), std::string::npos);

  // Every run leaves a trace (for mrtmp view): the world's scene with the arms' kinematic
  // trees and its states, the allocator's rounds, bids and allocation, the agents' tasks
  // and the motions they sent, merged in time order.
  ASSERT_TRUE(run.contains("trace")) << run.dump(2);
  const std::string trace = run["trace"]["file"];
  EXPECT_EQ(trace, dir + "/trace.jsonl");
  EXPECT_EQ(run["trace"]["skipped"], 0);
  const std::vector<json> events = ReadTrace(trace);
  EXPECT_EQ(run["trace"]["events"], events.size());
  std::map<std::string, std::multiset<std::string>> kinds;  // by source
  for (std::size_t i = 0; i < events.size(); ++i) {
    kinds[events[i]["source"]].insert(events[i]["kind"].get<std::string>());
    if (i > 0) {
      EXPECT_LE(events[i - 1]["t"].get<double>(), events[i]["t"].get<double>());
    }
  }
  for (const char* k : {"scene", "world"}) EXPECT_TRUE(kinds["world"].count(k)) << k;
  EXPECT_GT(kinds["world"].count("world"), 5u);
  for (const char* k : {"round", "bid", "allocation"})
    EXPECT_TRUE(kinds["allocator"].count(k)) << k;
  EXPECT_EQ(kinds["allocator"].count("picked"), 2u);
  EXPECT_EQ(kinds["r1"].count("plan") + kinds["r2"].count("plan") > 0, true);
  EXPECT_GE(kinds["r1"].count("task_end") + kinds["r2"].count("task_end"), 2u);
  for (const auto& e : events) {
    if (e["kind"] == "scene") {
      EXPECT_EQ(e["scene"]["objects"].size(), 16u);
      for (const auto& r : e["robots"]) EXPECT_GE(r["model"]["links"].size(), 8u) << r["id"];
    }
    if (e["kind"] == "bid" && e["feasible"]) {
      EXPECT_EQ(e["triangle"].size(), 3u) << e.dump();
    }
    if (e["kind"] == "world") {
      EXPECT_EQ(e["objects"].size(), 16u);
    }
  }
  for (const char* role : {"world", "allocator", "agent-r1", "agent-r2"})
    EXPECT_FALSE(std::filesystem::exists(dir + "/trace-" + role + ".jsonl")) << "merged";
}

// On a terminal (a pseudo-terminal from script(1)), a progress line follows the run:
// elapsed, targets picked, objects re-arranged, redrawn in place.
TEST(LauncherTest, ATerminalShowsTheRunsProgress) {
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  std::string command = Bin("mrtmp");
  for (const auto& a : LauncherArgs(domain, dir, {"--objects", "8", "--num-targets", "2"}))
    command += " " + a;
  const Outcome out = RunCommand("/usr/bin/script", {"-qefc", command, "/dev/null"});
  ASSERT_EQ(out.status, 0) << out.output;
  EXPECT_NE(out.output.find("\r\033[K[mrtmp] "), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("picked 0 of 2 targets, 0 objects re-arranged"), std::string::npos);
  EXPECT_NE(out.output.find("picked 2 of 2 targets, "), std::string::npos) << out.output;
  EXPECT_TRUE(ReadJson(dir + "/report.json").at("success").get<bool>());
}

TEST(LauncherTest, FourAgentsAroundALargerTable) {
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  // r2 clears five blockers one after the other: 236 s of simulated time, 78 s alone here
  // (the world's simulation took 73 CPU s of it), and 100 s was not enough beside another
  // test in CI.
  const Outcome out = RunCommand(
      Bin("mrtmp"),
      LauncherArgs(domain, dir, {"--robots", "4", "--objects", "24", "--num-targets", "4"}, 300s), 320s);
  ASSERT_EQ(out.status, 0) << out.output;
  const json run = ReadJson(dir + "/report.json");
  EXPECT_EQ(run.at("robots").size(), 4u);
  EXPECT_EQ(run.at("scene").at("targets").size(), 4u);
  ExpectHealthyRun(run, {"r1", "r2", "r3", "r4"});
}

// Work cells: two tables 3 m apart with two Pandas each, one world, one allocator. Each
// cell runs its own rounds: a round announces the targets of one cell to that cell's
// robots only, each target goes to a robot of its own cell, and no robot touches another
// cell's objects.
TEST(LauncherTest, TwoWorkCellsServedByOneAllocator) {
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  const Outcome out = RunCommand(
      Bin("mrtmp"),
      LauncherArgs(domain, dir, {"--cells", "2", "--objects", "8", "--num-targets", "1"}, 300s), 320s);
  ASSERT_EQ(out.status, 0) << out.output;
  EXPECT_NE(out.output.find("2 work cells: cell1 (r1,r2), cell2 (r3,r4)"), std::string::npos)
      << out.output;
  const json run = ReadJson(dir + "/report.json");
  EXPECT_EQ(run.at("scene").at("objects"), 16);
  ASSERT_EQ(run.at("scene").at("targets").size(), 2u);
  ExpectHealthyRun(run, {"r1", "r2", "r3", "r4"});
  const Scene scene = LoadScene(dir + "/scene.yaml");
  ASSERT_EQ(scene.tables.size(), 2u);
  const auto cell_of_target = [&](const std::string& t) {
    return scene.TableUnder(scene.FindObject(t)->X_WO.translation().head<2>())->id;
  };
  const json& allocator = ProcessReport(run, "allocator");
  std::set<std::string> cells;
  for (const auto& r : allocator.at("announcements")) {
    std::set<std::string> robot_cells, target_cells;
    for (const std::string robot : r.at("robots"))
      robot_cells.insert(scene.CellOf(*scene.FindRobot(robot)));
    for (const std::string target : r.at("targets")) target_cells.insert(cell_of_target(target));
    EXPECT_EQ(robot_cells.size(), 1u) << r.dump();
    EXPECT_EQ(robot_cells, target_cells) << r.dump();
  }
  for (const char* cell : {"cell1", "cell2"}) {
    const json& course = allocator.at("outcome").at("cells").at(cell);
    EXPECT_TRUE(course.at("success").get<bool>()) << course.dump();
    EXPECT_EQ(course.at("robots").size(), 2u);
  }
  // The allocation in force at the end holds both cells' picks.
  for (const auto& a : allocator.at("allocations").back().at("assignments")) {
    const std::string target = a.at("target"), robot = a.at("robot");
    EXPECT_EQ(scene.CellOf(*scene.FindRobot(robot)), cell_of_target(target)) << target;
    cells.insert(cell_of_target(target));
  }
  EXPECT_EQ(cells, (std::set<std::string>{"cell1", "cell2"})) << "one target per cell";
  // Each cell's items keep the epoch of that cell's own allocation, and no agent ran a task
  // again because the other cell's allocation came.
  std::set<std::uint64_t> item_epochs;
  for (const auto& [target, epoch] : allocator.at("allocations").back().at("target_epochs").items())
    item_epochs.insert(epoch.get<std::uint64_t>());
  EXPECT_EQ(item_epochs.size(), 2u) << allocator.at("allocations").back().dump();
  for (const char* robot : {"r1", "r2", "r3", "r4"}) {
    std::set<std::string> done;
    for (const auto& t : ProcessReport(run, std::string("agent ") + robot).at("tmp").at("tasks")) {
      if (!t.at("success").get<bool>()) continue;
      const std::string task =
          t.at("kind").get<std::string>() + " " + t.at("target").get<std::string>();
      EXPECT_TRUE(done.insert(task).second) << robot << " ran " << task << " twice";
    }
  }
  // Each agent planned with the robot YAML and SRDF the world shipped beside the URDF.
  for (const char* robot : {"r1", "r4"}) {
    const json& model =
        ProcessReport(run, std::string("agent ") + robot).at("tmp").at("robot_model");
    EXPECT_EQ(model.at("tool_frame"), "panda_hand_tcp") << model.dump();
    EXPECT_EQ(model.at("grasp_families").size(), 3u) << model.dump();
    EXPECT_EQ(model.at("srdf_disabled").size(), 11u) << model.dump();
    EXPECT_GE(model.at("never_checked").size(), 11u) << model.dump();
  }
  for (const auto& b : allocator.at("bids")) {
    const std::string target = b.at("target"), robot = b.at("robot");
    EXPECT_EQ(scene.CellOf(*scene.FindRobot(robot)), cell_of_target(target)) << b.dump();
  }
  // Every object grasped was grasped by a robot of its own cell, and each cell picked.
  const json& world = ProcessReport(run, "world");
  std::set<std::string> grasped_in;
  for (const auto& g : world.at("grasps")) {
    const std::string object = g.at("object"), robot = g.at("robot");
    EXPECT_EQ(scene.CellOf(*scene.FindRobot(robot)), cell_of_target(object)) << g.dump();
    grasped_in.insert(cell_of_target(object));
  }
  EXPECT_EQ(grasped_in, cells);
  // Out of each other's reach, the cells are simulated apart.
  EXPECT_EQ(world.at("simulation").at("systems"), json::parse(R"([["cell1"], ["cell2"]])"));
  EXPECT_NE(out.output.find("2 work cells in 2 Simbody systems: cell1, cell2"), std::string::npos);
  // The trace's scene has both tables, for the replay page to draw.
  int scenes = 0;
  for (const auto& e : ReadTrace(run["trace"]["file"])) {
    if (e["kind"] != "scene") continue;
    ++scenes;
    ASSERT_EQ(e["scene"]["tables"].size(), 2u);
    EXPECT_EQ(e["scene"]["tables"][1]["id"], "cell2");
  }
  EXPECT_EQ(scenes, 1);
  // Each agent reads the motion claims of its own cell only.
  EXPECT_NE(out.output.find("[agent r1] work cell cell1: reading the motion claims of r1,r2 only"),
            std::string::npos);
  EXPECT_NE(out.output.find("[agent r4] work cell cell2: reading the motion claims of r3,r4 only"),
            std::string::npos);
  // And the arm and object states of its own cell only, from the start: it never hears
  // an arm of the other cell.
  EXPECT_NE(out.output.find("[agent r3] work cell cell2: reading the arm and object states of "
                            "this cell only"),
            std::string::npos);
  ExpectAgentsReadTheirOwnCellOnly(run, scene, {"r1", "r2", "r3", "r4"});
}

TEST(LauncherTest, SceneFileWithChosenTargets) {
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  const Outcome out = RunCommand(
      Bin("mrtmp"),
      LauncherArgs(domain, dir,
              {"--scene", Source("deploy/scenes/two_pandas_example.yaml"), "--targets", "o2,t1"}));
  ASSERT_EQ(out.status, 0) << out.output;
  const json run = ReadJson(dir + "/report.json");
  EXPECT_EQ(run.at("scene").at("name"), "two_pandas_example");
  EXPECT_EQ(run.at("scene").at("targets"), (std::vector<std::string>{"o2", "t1"}));
  ExpectHealthyRun(run, {"r1", "r2"});
}

// A mixed team: a Panda and a UR5e with its Robotiq 2F-85, from a scene file and generated
// (`--robot-models`, cycled over the robots), each pick every target with no collision:
// each arm keeps clear of the other in the other's own shape, both in the greedy and the
// makespan allocation.
TEST(LauncherTest, APandaAndAUr5ePickEveryTargetTogether) {
  const std::vector<std::vector<std::string>> runs = {
      {"--scene", Source("deploy/scenes/mixed_panda_ur5e.yaml"), "--allocation", "makespan"},
      {"--robot-models", "panda,ur5e", "--objects", "20", "--seed", "1", "--num-targets", "2"},
  };
  for (const auto& args : runs) {
    const DomainLock domain = DomainLock::Acquire();
    const std::string dir = FreshDir();
    const Outcome out = RunCommand(Bin("mrtmp"), LauncherArgs(domain, dir, args));
    ASSERT_EQ(out.status, 0) << out.output;
    const json run = ReadJson(dir + "/report.json");
    ExpectHealthyRun(run, {"r1", "r2"});
    const json& r2 = ProcessReport(run, "agent r2").at("tmp").at("robot_model");
    EXPECT_EQ(r2.at("name"), "ur5e") << r2.dump();
    EXPECT_EQ(ProcessReport(run, "agent r1").at("tmp").at("robot_model").at("name"), "panda");
  }
}

// `--secure`: the launcher makes the run's certificates and every role authenticates with
// its own; the run is the same.
TEST(LauncherTest, ASecureRunPicksEveryTarget) {
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  const Outcome out = RunCommand(
      Bin("mrtmp"), LauncherArgs(domain, dir, {"--secure", "--objects", "8", "--num-targets", "2"}));
  ASSERT_EQ(out.status, 0) << out.output;
  const json run = ReadJson(dir + "/report.json");
  ExpectHealthyRun(run, {"r1", "r2"});
  for (const auto& p : run.at("processes")) {
    EXPECT_EQ(p.at("report").at("security"), dir + "/security") << p.at("name");
  }
  for (const char* f :
       {"identity_ca.pem", "governance.p7s", "agent-r2.pem", "permissions_agent-r2.p7s"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/security/" + f)) << f;
  }
  EXPECT_NE(out.output.find("DDS-Security on"), std::string::npos) << out.output;
}

// Work cells under DDS-Security: every cell picks its target. The agents read every cell's
// arm and object states there (a second writer of a topic in a partition of its own did
// not reach them under Fast DDS 2.9's security).
TEST(LauncherTest, ASecureRunOfTwoWorkCellsPicksEveryTarget) {
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  const Outcome out = RunCommand(
      Bin("mrtmp"),
      LauncherArgs(domain, dir, {"--secure", "--cells", "2", "--objects", "4", "--num-targets", "1"}));
  ASSERT_EQ(out.status, 0) << out.output;
  const json run = ReadJson(dir + "/report.json");
  ExpectHealthyRun(run, {"r1", "r2", "r3", "r4"});
  EXPECT_NE(out.output.find("[agent r1] work cell cell1: reading the motion claims of r1,r2 only"),
            std::string::npos)
      << out.output;
  EXPECT_NE(out.output.find("[agent r1] work cell cell1: DDS-Security: reading every cell's arm "
                            "and object states"),
            std::string::npos)
      << out.output;
}

// A run that waits for an agent nobody starts, to be interrupted.
struct WaitingRun {
  DomainLock domain = DomainLock::Acquire();
  std::string dir = FreshDir();
  Background bg;
  std::size_t launcher = 0;

  WaitingRun() {
    launcher = bg.Start("mrtmp", Bin("mrtmp"),
                        LauncherArgs(domain, dir, {"--agents", "r1", "--agent-wait", "60"}));
  }
  // Waits until the world, the allocator and r1's agent run (r2's never comes).
  bool AllStarted() {
    return bg.WaitFor(
               [&] {
                 return bg.output().find("[agent r1] have the whole scene") != std::string::npos;
               },
               20s) &&
           ProcessesOnDomain(domain.id()).size() == 4;  // with the launcher
  }
};

TEST(LauncherTest, SigintStopsEveryRoleAndLeavesNoProcess) {
  WaitingRun run;
  ASSERT_TRUE(run.AllStarted()) << run.bg.output();
  ::kill(run.bg.child(run.launcher).pid, SIGINT);
  ASSERT_TRUE(run.bg.WaitAll(15s)) << run.bg.output();
  EXPECT_EQ(run.bg.child(run.launcher).status(), 128 + SIGINT);
  EXPECT_TRUE(ProcessesOnDomain(run.domain.id()).empty());
  // The roles stopped cleanly on the forwarded signal and still wrote their reports.
  const json report = ReadJson(run.dir + "/report.json");
  EXPECT_FALSE(report.at("success").get<bool>());
  for (const auto& p : report.at("processes")) {
    EXPECT_EQ(p.at("exit_status"), 128 + SIGTERM) << p.at("name");
    EXPECT_TRUE(p.contains("report")) << p.at("name");
  }
}

TEST(LauncherTest, SigkillOfTheLauncherTakesItsChildrenAlong) {
  WaitingRun run;
  ASSERT_TRUE(run.AllStarted()) << run.bg.output();
  const auto children = ProcessesOnDomain(run.domain.id());
  ::kill(run.bg.child(run.launcher).pid, SIGKILL);
  ASSERT_TRUE(run.bg.WaitAll(5s));
  // The kernel ends them (PR_SET_PDEATHSIG); nothing is orphaned.
  const auto end = std::chrono::steady_clock::now() + 5s;
  while (!ProcessesOnDomain(run.domain.id()).empty() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_TRUE(ProcessesOnDomain(run.domain.id()).empty()) << children.size() << " children";
}

// An agent killed during the run whose restart cannot start (here its launch prefix is
// gone): the launcher says so, the run goes on without it and its report is written.
TEST(LauncherTest, AnAgentThatCannotBeRestartedIsLeftBehind) {
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  const std::string wrap = dir + "/once.sh";  // starts the agent once, then is gone
  {
    std::ofstream out(wrap);
    out << "#!/bin/sh\nrm -f \"$0\"\nexec \"$@\"\n";
  }
  std::filesystem::permissions(wrap, std::filesystem::perms::owner_all);
  Background bg;
  const std::size_t launcher =
      bg.Start("mrtmp", Bin("mrtmp"),
               LauncherArgs(domain, dir,
                            {"--objects", "16", "--seed", "3", "--restart",
                             "agents,allocator,world", "--launch-prefix", "r1=" + wrap}));
  ASSERT_TRUE(bg.WaitFor(
      [&] { return bg.output().find("[agent r1] have the whole scene") != std::string::npos; },
      30s))
      << bg.output();
  const auto r1 = deploy::FindProcesses(
      {{"--domain", std::to_string(domain.id())}, {"--robot", "r1"}}, "mrtmp-agent");
  ASSERT_EQ(r1.size(), 1u) << bg.output();
  ::kill(r1.front(), SIGKILL);
  ASSERT_TRUE(bg.WaitAll(std::chrono::duration_cast<std::chrono::milliseconds>(200s * TimeScale())))
      << bg.output();
  EXPECT_NE(bg.output().find("agent r1 could not be restarted (cannot start " + wrap),
            std::string::npos)
      << bg.output();
  EXPECT_TRUE(ProcessesOnDomain(domain.id()).empty());
  const json run = ReadJson(dir + "/report.json");
  ASSERT_EQ(run.at("faults").size(), 1u) << run.at("faults").dump(2);
  const json& fault = run["faults"][0];
  EXPECT_EQ(fault.at("process"), "agent r1");
  EXPECT_EQ(fault.at("status"), 128 + SIGKILL);
  EXPECT_FALSE(fault.contains("restarted_at_s"));
  EXPECT_NE(fault.value("restart_error", "").find("No such file"), std::string::npos)
      << fault.dump();
  for (const json& p : run.at("processes")) EXPECT_EQ(p.at("restarts"), 0) << p.at("name");
  // Its verdict is the run's: r2 alone picks what it can reach.
  EXPECT_EQ(bg.child(launcher).status(), run.at("success").get<bool>() ? 0 : 1);
}

// A CPU cgroup whose processes share `share` of one core, in periods of `period_s` (cgroup
// v2's cpu.max, or v1's CFS quota), removed at the end; none where this host lets the test
// make one.
class CpuLimit {
 public:
  static std::unique_ptr<CpuLimit> Make(double share, double period_s) {
    namespace fs = std::filesystem;
    const std::string name = "mrtmp-test-" + std::to_string(::getpid());
    const long period = std::lround(period_s * 1e6), quota = std::lround(share * period);
    std::ifstream controllers("/sys/fs/cgroup/cgroup.controllers");
    std::string line;
    std::getline(controllers, line);
    std::error_code ec;
    if (line.find("cpu") != std::string::npos) {  // v2
      const fs::path dir = fs::path("/sys/fs/cgroup") / name;
      if (!fs::create_directory(dir, ec) || ec) return nullptr;
      if (!(std::ofstream(dir / "cpu.max") << quota << " " << period)) return Gone(dir);
      return std::unique_ptr<CpuLimit>(new CpuLimit(dir));
    }
    const fs::path dir = fs::path("/sys/fs/cgroup/cpu") / name;  // v1
    if (!fs::create_directory(dir, ec) || ec) return nullptr;
    if (!(std::ofstream(dir / "cpu.cfs_period_us") << period) ||
        !(std::ofstream(dir / "cpu.cfs_quota_us") << quota))
      return Gone(dir);
    return std::unique_ptr<CpuLimit>(new CpuLimit(dir));
  }
  ~CpuLimit() { ::rmdir(dir_.c_str()); }  // its processes are gone by then
  std::string procs() const { return (dir_ / "cgroup.procs").string(); }
  // cpu.stat: how often, and how long, the limit held its processes back.
  std::string stat() const {
    std::ifstream in(dir_ / "cpu.stat");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

 private:
  explicit CpuLimit(std::filesystem::path dir) : dir_(std::move(dir)) {}
  static std::unique_ptr<CpuLimit> Gone(const std::filesystem::path& dir) {
    ::rmdir(dir.c_str());
    return nullptr;
  }
  std::filesystem::path dir_;
};

// A process inside `limit` that wants a whole core: what the others there get is what it
// leaves them. Killed at the end.
class CpuHog {
 public:
  explicit CpuHog(const CpuLimit& limit) {
    const std::string procs = limit.procs();
    pid_ = ::fork();
    if (pid_ == 0) {  // only system calls after a fork of a threaded process
      const std::string self = std::to_string(::getpid());
      const int fd = ::open(procs.c_str(), O_WRONLY);
      if (fd < 0 || ::write(fd, self.data(), self.size()) < 0) ::_exit(1);
      ::close(fd);
      for (volatile unsigned long i = 0;; i = i + 1) {
      }
    }
  }
  ~CpuHog() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }

 private:
  pid_t pid_ = -1;
};

// Overload slows a run down; it never ends one. Both agents share a tenth of one core
// with a process that wants it all (a CPU cgroup, 50 ms in every 0.5 s): they stand still
// for most of every half second (below the 1 s lease), far longer than the allocator's
// deadlines here (bids and acknowledgements within 0.1 s). The allocator waits for agents
// that have not bid yet and sends an allocation not acknowledged in time again, and the
// run picks every target. Without either, the run fails (no bids, or no acknowledgement,
// in time).
TEST(LauncherTest, StarvedAgentsSlowTheRunDownWithoutEndingIt) {
  const auto limit = CpuLimit::Make(0.1, 0.5);
  if (!limit) GTEST_SKIP() << "this host lets the test make no CPU cgroup";
  const CpuHog hog(*limit);
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  const std::string wrap = dir + "/starve.sh";  // the agent, inside the cgroup
  {
    std::ofstream out(wrap);
    out << "#!/bin/sh\necho $$ > " << limit->procs() << "\nexec \"$@\"\n";
  }
  std::filesystem::permissions(wrap, std::filesystem::perms::owner_all);
  const Outcome out = RunCommand(
      Bin("mrtmp"),
      LauncherArgs(domain, dir,
                   {"--objects", "16", "--seed", "3", "--ack-timeout", "0.1", "--bid-timeout",
                    "0.1", "--launch-prefix", "r1=" + wrap, "--launch-prefix", "r2=" + wrap},
                   300s));
  ASSERT_EQ(out.status, 0) << out.output;
  const json run = ReadJson(dir + "/report.json");
  ExpectHealthyRun(run, {"r1", "r2"});
  const json& allocator = ProcessReport(run, "allocator");
  EXPECT_EQ(allocator.at("received").at("agents_found_hung"), 0) << "slow, not hung";
  std::cout << "allocations sent again: " << allocator.at("allocations_resent")
            << "; newest round: " << allocator.at("round_seconds").dump() << "\n"
            << limit->stat();
}

TEST(LauncherTest, AnExternalAgentJoinsALaunchedRun) {
  WaitingRun run;
  ASSERT_TRUE(run.AllStarted()) << run.bg.output();
  const std::size_t r2 = run.bg.Start("r2", Bin("mrtmp-agent"),
                                      {"--domain", std::to_string(run.domain.id()), "--robot", "r2",
                                       "--report", run.dir + "/r2-own.json"});
  // A whole run of the default scene: 15 to 30 s here, longer beside the fault suite.
  ASSERT_TRUE(run.bg.WaitAll(100s)) << run.bg.output();
  EXPECT_EQ(run.bg.child(run.launcher).status(), 0) << run.bg.output();
  EXPECT_EQ(run.bg.child(r2).status(), 0);
  const json report = ReadJson(run.dir + "/report.json");
  EXPECT_TRUE(report.at("success").get<bool>());
  EXPECT_EQ(ProcessReport(report, "allocator").at("announcements")[0].at("robots"),
            (std::vector<std::string>{"r1", "r2"}));
  EXPECT_EQ(ReadJson(run.dir + "/r2-own.json").at("received").at("scene").at("digest"),
            report.at("scene").at("digest"));
}

}  // namespace
}  // namespace mrtmp::test
