// Every role started by hand, each in its own process, gives the same result as `mrtmp run`.
#include <gtest/gtest.h>

#include "test_support.h"

namespace mrtmp::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

TEST(HandStartedTest, RolesInSeparateProcessesCompleteTheRun) {
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  const std::string scene = dir + "/scene.yaml";
  const Outcome gen = RunCommand(
      Bin("mrtmp"), {"scene", "generate", "--objects", "9", "--seed", "11", "-o", scene});
  ASSERT_EQ(gen.status, 0) << gen.output;

  const std::vector<std::string> common = {"--domain", std::to_string(domain.id())};
  auto args = [&](const std::string& report, std::vector<std::string> own) {
    std::vector<std::string> a = common;
    a.push_back("--report");
    a.push_back(dir + "/" + report + ".json");
    a.insert(a.end(), own.begin(), own.end());
    return a;
  };
  // Agents first: they wait for the world and the allocator.
  Background bg;
  const std::vector<std::pair<std::string, std::size_t>> roles = {
      {"agent r2", bg.Start("agent r2", Bin("mrtmp-agent"), args("r2", {"--robot", "r2"}))},
      {"allocator", bg.Start("allocator", Bin("mrtmp-allocator"), args("allocator", {}))},
      {"agent r1", bg.Start("agent r1", Bin("mrtmp-agent"), args("r1", {"--robot", "r1"}))},
      {"world", bg.Start("world", Bin("mrtmp-world"),
                         args("world", {"--scene", scene, "--time-scale", "0"}))}};
  ASSERT_TRUE(bg.WaitAll(60s)) << bg.output();

  // The same account as `mrtmp run` gives, assembled from the four reports.
  json run = {{"processes", json::array()}};
  bool all_ok = true;
  for (const auto& [name, index] : roles) {
    const std::string file = name == "agent r1" ? "r1" : name == "agent r2" ? "r2" : name;
    run["processes"].push_back({{"name", name},
                                {"pid", bg.child(index).pid},
                                {"exit_status", bg.child(index).status()},
                                {"report", ReadJson(dir + "/" + file + ".json")}});
    all_ok = all_ok && bg.child(index).status() == 0;
  }
  const json& world = ProcessReport(run, "world");
  run["scene"] = {{"digest", world.at("scene").at("digest")},
                  {"objects", world.at("scene").at("objects")},
                  {"targets", world.at("scene").at("targets")}};
  run["success"] =
      all_ok && ProcessReport(run, "allocator").at("outcome").at("success").get<bool>();
  run["summary"] = bg.output();
  ExpectHealthyRun(run, {"r1", "r2"});
  EXPECT_EQ(world.at("scene").at("objects"), 9);
}

}  // namespace
}  // namespace mrtmp::test
