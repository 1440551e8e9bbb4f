#include "test_support.h"

#include <dirent.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "mrtmp/common/paths.h"

namespace mrtmp::test {

std::string Bin(const std::string& name) {
  // deploy/tsan.sh runs these tests against roles built with ThreadSanitizer elsewhere.
  const char* dir = std::getenv("MRTMP_TEST_BIN_DIR");
  return std::string(dir && *dir ? dir : MRTMP_BIN_DIR) + "/" + name;
}

std::string Source(const std::string& relative) {
  return std::string(MRTMP_SOURCE_DIR) + "/" + relative;
}

std::string FreshDir() {
  static std::atomic<int> n{0};
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir = ::testing::TempDir() + "/mrtmp-" + std::to_string(::getpid()) + "-" +
                          (info ? std::string(info->name()) : "x") + "-" + std::to_string(n++);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

double TimeScale() {
  static const double scale = [] {
    const char* text = std::getenv("MRTMP_TEST_TIME_SCALE");
    const double s = text ? std::atof(text) : 1.0;
    return s >= 1.0 ? s : 1.0;
  }();
  return scale;
}

std::vector<std::string> RunArgs(const DomainLock& domain, const std::string& dir,
                                 std::chrono::seconds run_limit) {
  run_limit = std::chrono::seconds(static_cast<long>(run_limit.count() * TimeScale()));
  return {"run",
          "--domain",
          std::to_string(domain.id()),
          "--run-dir",
          dir,
          "--report",
          dir + "/report.json",
          "--timeout",
          std::to_string(run_limit.count())};
}

Outcome RunCommand(const std::string& exe, const std::vector<std::string>& args,
                   std::chrono::seconds timeout) {
  Background bg;
  const std::size_t i = bg.Start("cmd", exe, args);
  if (!bg.WaitAll(timeout)) bg.supervisor().StopAll(std::chrono::milliseconds(2000));
  return {bg.child(i).status(), bg.output()};
}

std::size_t Background::Start(const std::string& name, const std::string& exe,
                              const std::vector<std::string>& args) {
  return supervisor_.Spawn({name, exe, args});
}

bool Background::WaitFor(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() +
                   std::chrono::milliseconds(static_cast<long>(timeout.count() * TimeScale()));
  while (!pred() && std::chrono::steady_clock::now() < end) {
    supervisor_.Poll(std::chrono::milliseconds(50));
  }
  return pred();
}

bool Background::WaitAll(std::chrono::milliseconds timeout) {
  return WaitFor([&] { return !supervisor_.AnyRunning(); }, timeout);
}

std::vector<pid_t> ProcessesOnDomain(int domain) {
  return deploy::FindProcesses({{"--domain", std::to_string(domain)}});
}

nlohmann::json ReadJson(const std::string& path) { return nlohmann::json::parse(ReadFile(path)); }

const nlohmann::json& ProcessReport(const nlohmann::json& run, const std::string& name) {
  for (const auto& p : run.at("processes")) {
    if (p.at("name") == name) return p.at("report");
  }
  throw std::runtime_error("no process " + name + " in the run report");
}

// What a user checks after a run: it succeeded, each role was its own process, every agent
// rebuilt exactly the scene the world served, knows its arm and got the announcement.
nlohmann::json AssembleRun(const Background& bg, const std::vector<StartedRole>& roles) {
  using nlohmann::json;
  json run = {{"processes", json::array()}};
  bool all_ok = true;
  std::string outputs;
  for (const auto& r : roles) {
    run["processes"].push_back({{"name", r.name},
                                {"pid", bg.child(r.index).pid},
                                {"exit_status", bg.child(r.index).status()},
                                {"report", ReadJson(r.report)}});
    all_ok = all_ok && bg.child(r.index).status() == 0;
  }
  const json& world = ProcessReport(run, "world");
  run["scene"] = {{"digest", world.at("scene").at("digest")},
                  {"objects", world.at("scene").at("objects")},
                  {"targets", world.at("scene").at("targets")}};
  run["success"] =
      all_ok && ProcessReport(run, "allocator").at("outcome").at("success").get<bool>();
  run["summary"] = bg.output();
  return run;
}

void ExpectHealthyRun(const nlohmann::json& run, const std::vector<std::string>& robots) {
  using nlohmann::json;
  ASSERT_TRUE(run.at("success").get<bool>()) << run.at("summary");
  const std::string digest = run.at("scene").at("digest");
  const std::size_t objects = run.at("scene").at("objects");
  const auto targets = run.at("scene").at("targets").get<std::vector<std::string>>();

  std::set<long> pids;
  for (const auto& p : run.at("processes")) {
    EXPECT_EQ(p.at("exit_status"), 0) << p.at("name");
    EXPECT_EQ(p.at("report").at("pid"), p.at("pid")) << "the report is the process's own";
    pids.insert(p.at("pid").get<long>());
  }
  EXPECT_EQ(pids.size(), robots.size() + 2) << "world, allocator and one process per agent";

  const json& world = ProcessReport(run, "world");
  EXPECT_EQ(world.at("scene").at("digest"), digest);
  EXPECT_GE(world.at("published").at("mrtmp/world/object"), objects);
  // The job is done: every target picked into a safe region, no collision on the way.
  EXPECT_EQ(world.at("execution").at("collision_events"), 0)
      << world.at("execution").at("collisions").dump();
  if (run.contains("collisions")) {  // the launcher's summary says the same
    EXPECT_EQ(run.at("collisions"), 0);
    EXPECT_EQ(run.at("targets_picked"), targets.size());
    EXPECT_EQ(run.at("targets_total"), targets.size());
  }
  for (const auto& t : targets) {
    EXPECT_EQ(world.at("objects").at(t).at("status"), "in_safe_region") << t;
  }
  for (const auto& id : robots) {
    EXPECT_TRUE(world.at("received").at("agents").at(id).at("scene_complete").get<bool>()) << id;
  }

  const json& allocator = ProcessReport(run, "allocator");
  EXPECT_TRUE(allocator.at("outcome").at("success").get<bool>());
  // One round per work cell (one cell when the report lists none), announcing that cell's
  // targets to its robots; each robot is invited once.
  const std::size_t cells =
      allocator.at("outcome").contains("cells") ? allocator.at("outcome").at("cells").size() : 1;
  const json& announcements = allocator.at("announcements");
  ASSERT_EQ(announcements.size(), cells);
  if (cells == 1) {
    EXPECT_EQ(announcements[0].at("targets"), targets);
    EXPECT_EQ(announcements[0].at("robots"), robots);
  }
  std::map<std::string, json> round_of;  // robot -> the announcement that invited it
  std::multiset<std::string> announced;
  std::size_t expected_bids = 0;
  for (const auto& a : announcements) {
    for (const auto& t : a.at("targets")) announced.insert(t.get<std::string>());
    for (const auto& r : a.at("robots")) {
      EXPECT_TRUE(round_of.emplace(r.get<std::string>(), a).second) << r << " invited twice";
    }
    expected_bids += a.at("robots").size() * a.at("targets").size();
  }
  EXPECT_EQ(announced, std::multiset<std::string>(targets.begin(), targets.end()));
  EXPECT_EQ(round_of.size(), robots.size());
  // One allocation per cell; the last (the cells' merged) has every target assigned to one
  // of the robots, or no robot can reach it.
  ASSERT_EQ(allocator.at("allocations").size(), cells);
  const json& allocation = allocator.at("allocations").back();
  std::set<std::string> covered;
  for (const auto& a : allocation.at("assignments")) {
    covered.insert(a.at("target").get<std::string>());
    EXPECT_NE(std::find(robots.begin(), robots.end(), a.at("robot").get<std::string>()),
              robots.end());
    EXPECT_NEAR(a.at("utility").get<double>(), 1.0 / (1 + a.at("rearrangements").get<int>()),
                1e-12);
  }
  for (const auto& t : allocation.at("unallocatable")) covered.insert(t.get<std::string>());
  EXPECT_EQ(covered, std::set<std::string>(targets.begin(), targets.end()));
  EXPECT_EQ(allocation.at("assignments").size() + allocation.at("unallocatable").size(),
            targets.size())
      << "no target twice";
  EXPECT_EQ(allocator.at("bids").size(), expected_bids);
  EXPECT_EQ(allocator.at("received").at("bids_refused"), 0);

  for (const auto& id : robots) {
    SCOPED_TRACE("agent " + id);
    const json& agent = ProcessReport(run, "agent " + id);
    const json& got = agent.at("received");
    EXPECT_EQ(agent.at("robot"), id);
    // The scene rebuilt from messages: the whole scene, or with work cells the statics and
    // the objects the world writes for the agent's cell (every object under DDS-Security),
    // as the world digests them.
    std::string own_digest = digest;
    std::size_t own_objects = objects;
    if (cells > 1) {
      const std::string cell = got.at("scene").at("cell");
      const auto& of_world = world.at("scene").at("cells");
      const auto c = std::find_if(of_world.begin(), of_world.end(),
                                  [&](const json& c) { return c.at("id") == cell; });
      ASSERT_NE(c, of_world.end()) << "cell '" << cell << "' in the world's report";
      own_digest = c->at("digest");
      own_objects = c->at("objects");
    }
    EXPECT_EQ(got.at("scene").at("digest"), own_digest) << "the scene rebuilt from messages";
    EXPECT_EQ(got.at("scene").at("objects_known"), own_objects);
    EXPECT_EQ(got.at("scene").at("targets"), targets);
    // Its own arm as its description has it, the hand open as the robot YAML says.
    const json& model = agent.at("tmp").at("robot_model");
    EXPECT_EQ(got.at("own_arm").at("positions").size(),
              got.at("robot_description").at("joints").get<std::size_t>());
    EXPECT_DOUBLE_EQ(got.at("own_arm").at("gripper_width").get<double>(),
                     model.at("open_width").get<double>());
    EXPECT_EQ(got.at("robot_description").at("name"), model.at("name"));
    EXPECT_TRUE(got.at("allocator_seen").get<bool>());
    // It heard every cell's round, bid for every target of its own and holds the queue
    // the allocator gave it.
    ASSERT_EQ(got.at("announcements").size(), cells);
    ASSERT_TRUE(round_of.count(id));
    const json& own = round_of.at(id);
    const auto& heard = got.at("announcements");
    EXPECT_TRUE(std::any_of(heard.begin(), heard.end(), [&](const json& h) {
      return h.at("round") == own.at("round") && h.at("targets") == own.at("targets");
    })) << heard.dump();
    EXPECT_TRUE(got.at("run_outcome").at("success").get<bool>());
    EXPECT_EQ(got.at("bids").size(), own.at("targets").size());
    std::vector<std::string> queue;
    const auto& queues = allocation.at("queues");
    if (queues.contains(id)) queue = queues.at(id).get<std::vector<std::string>>();
    EXPECT_EQ(got.at("queue").get<std::vector<std::string>>(), queue);
    for (const auto& [topic, counts] : got.at("samples").items()) {
      EXPECT_EQ(counts.at("rejected"), 0) << topic;
    }
  }
}

void ExpectAgentsReadTheirOwnCellOnly(const nlohmann::json& run, const Scene& scene,
                                      const std::vector<std::string>& robots) {
  const auto heard = [&](const std::string& agent, const std::string& arm) {
    const nlohmann::json& counts =
        ProcessReport(run, "agent " + agent).at("received").at("arm_samples");
    return counts.contains(arm) ? counts.at(arm).get<double>() : 0.0;
  };
  for (const std::string& agent : robots) {
    SCOPED_TRACE("agent " + agent);
    const std::string& cell = scene.CellOf(*scene.FindRobot(agent));
    for (const std::string& arm : robots) {
      if (scene.CellOf(*scene.FindRobot(arm)) == cell) {
        EXPECT_GT(heard(agent, arm), 0) << arm;
      } else {
        EXPECT_EQ(heard(agent, arm), 0) << arm;
      }
    }
    Scene own = scene;
    own.objects.clear();
    for (const auto& o : scene.objects) {
      if (scene.NearestTable(o.X_WO.translation().head<2>()).id == cell) own.objects.push_back(o);
    }
    const nlohmann::json& got = ProcessReport(run, "agent " + agent).at("received").at("scene");
    EXPECT_EQ(got.at("cell"), cell);
    EXPECT_EQ(got.at("digest"), SceneDigest(own));
    EXPECT_EQ(got.at("objects_known"), own.objects.size());
  }
}

}  // namespace mrtmp::test
