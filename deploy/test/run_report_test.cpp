// The launcher's merging of the roles' reports (run_report.cpp): what the summary reads is
// checked first, and a report that fails is kept apart with the file and field named.
#include <unistd.h>

#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "../src/launcher_internal.h"
#include "mrtmp/common/paths.h"

namespace mrtmp::deploy {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json AgentReport() {
  return {{"tmp",
           {{"tasks", json::array({{{"kind", "pick"}, {"target", "t1"}, {"success", true}}})},
            {"network_depth", 2},
            {"task_planning_s", 0.1},
            {"motion_planning_s", 0.2},
            {"motion_planning_attempts", 3},
            {"objects_rearranged", 1},
            {"execution_attempts", 2},
            {"execution_sim_s", 4.5},
            {"last_done_sim_s", 9.0}}}};
}

json AllocatorReport() {
  return {{"outcome",
           {{"success", true},
            {"summary", "1 of 1 picked"},
            {"targets", {{"t1", {{"status", "picked"}}}}}}},
          {"target_requests", json::array()},
          {"allocations", json::array({{{"mode", "greedy"}}})},
          {"bids", json::array()}};
}

json WorldReport() { return {{"execution", {{"collisions", json::array()}}}}; }

TEST(RunReportTest, TheRolesReportsAsTheyWriteThemPass) {
  EXPECT_TRUE(CheckRoleReport(AgentReport(), "agent"));
  EXPECT_TRUE(CheckRoleReport(AllocatorReport(), "allocator"));
  EXPECT_TRUE(CheckRoleReport(WorldReport(), "world"));
  // An agent that failed before its worker started has no "tmp"; a world that executed
  // nothing, no "execution".
  EXPECT_TRUE(CheckRoleReport(json::object(), "agent"));
  EXPECT_TRUE(CheckRoleReport(json::object(), "world"));
}

TEST(RunReportTest, AMissingOrMistypedFieldIsNamed) {
  const auto why = [](json r, const std::string& role) {
    const Check c = CheckRoleReport(r, role);
    return c ? std::string("passed") : c.error();
  };
  json a = AgentReport();
  a["tmp"].erase("tasks");
  EXPECT_EQ(why(a, "agent"), "/tmp/tasks: missing (expected array)");
  a = AgentReport();
  a["tmp"]["network_depth"] = "deep";
  EXPECT_EQ(why(a, "agent"), "/tmp/network_depth: expected integer, found string");
  a = AgentReport();
  a["tmp"]["tasks"][0]["success"] = 1;
  EXPECT_EQ(why(a, "agent"), "/tmp/tasks/0/success: expected boolean, found number");
  json l = AllocatorReport();
  l["outcome"]["success"] = "yes";
  EXPECT_EQ(why(l, "allocator"), "/outcome/success: expected boolean, found string");
  l = AllocatorReport();
  l["allocations"][0].erase("mode");
  EXPECT_EQ(why(l, "allocator"), "/allocations/0/mode: missing (expected string)");
  l = AllocatorReport();
  l["outcome"]["targets"]["t1"] = "picked";
  EXPECT_EQ(why(l, "allocator"), "/outcome/targets/t1: expected object, found string");
  l = AllocatorReport();
  l.erase("bids");
  EXPECT_EQ(why(l, "allocator"), "/bids: missing (expected array)");
  json w = WorldReport();
  w["execution"]["collisions"] = 3;
  EXPECT_EQ(why(w, "world"), "/execution/collisions: expected array, found number");
  EXPECT_EQ(why(json::array(), "world"), "expected an object, found array");
  EXPECT_EQ(why(nullptr, "agent"), "expected an object, found null");
}

// A scratch directory, removed with everything in it.
struct ScratchDir {
  fs::path path = fs::temp_directory_path() / ("mrtmp-run-report-" + std::to_string(::getpid()));
  ScratchDir() { fs::create_directories(path); }
  ~ScratchDir() { fs::remove_all(path); }
  std::string File(const std::string& name, const std::string& text) const {
    const std::string f = (path / name).string();
    WriteFileAtomically(f, text);
    return f;
  }
};

TEST(RunReportTest, BadReportsAreKeptApartAndTheSummaryAndTableGoOnWithoutThem) {
  ScratchDir dir;
  Scene scene;
  scene.name = "two";
  for (const char* id : {"r1", "r2", "r3"}) {
    SceneRobot r;
    r.id = id;
    scene.robots.push_back(r);
  }
  scene.targets = {"t1"};
  json bad_agent = AgentReport();
  bad_agent["tmp"]["task_planning_s"] = "slow";
  const std::vector<Started> started = {
      {"world", "world", "", dir.File("world.json", WorldReport().dump())},
      {"allocator", "allocator", "", dir.File("allocator.json", AllocatorReport().dump())},
      {"agent r1", "agent", "r1", dir.File("agent-r1.json", AgentReport().dump())},
      {"agent r2", "agent", "r2", dir.File("agent-r2.json", bad_agent.dump())},
      {"agent r3", "agent", "r3", dir.File("agent-r3.json", "{\"tmp\": [1, 2")}};
  json report = MergeReports(scene, {"r1", "r2", "r3"}, 7, dir.path.string(), started);
  const json& p = report["processes"];
  ASSERT_EQ(p.size(), 5u);
  EXPECT_TRUE(p[2].contains("report"));
  EXPECT_FALSE(p[3].contains("report"));
  EXPECT_EQ(p[3]["report_error"],
            started[3].report + ": /tmp/task_planning_s: expected number, found string");
  EXPECT_EQ(p[3]["report_unusable"], bad_agent) << "nothing is lost";
  ASSERT_TRUE(p[4].contains("report_error"));
  EXPECT_EQ(p[4]["report_error"].get<std::string>().rfind(started[4].report + ": ", 0), 0u)
      << p[4]["report_error"];
  EXPECT_FALSE(p[4].contains("report"));

  Summarise(report, 1.5);
  EXPECT_EQ(report["targets_picked"], 1);
  EXPECT_EQ(report["makespan_s"], 9.0);
  std::ostringstream table;
  PrintTable(report, table);
  EXPECT_NE(table.str().find("r1       t1"), std::string::npos) << table.str();
  EXPECT_NE(table.str().find("r2       (no agent report)"), std::string::npos) << table.str();
  EXPECT_NE(table.str().find("r3       (no agent report)"), std::string::npos) << table.str();
}

}  // namespace
}  // namespace mrtmp::deploy
