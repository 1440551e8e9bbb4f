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
  const auto role = [&](const std::string& name, const std::string& exe, const std::string& report,
                        std::vector<std::string> own) {
    return StartedRole{name, bg.Start(name, Bin(exe), args(report, std::move(own))),
                       dir + "/" + report + ".json"};
  };
  const std::vector<StartedRole> roles = {
      role("agent r2", "mrtmp-agent", "r2", {"--robot", "r2"}),
      role("allocator", "mrtmp-allocator", "allocator", {}),
      role("agent r1", "mrtmp-agent", "r1", {"--robot", "r1"}),
      role("world", "mrtmp-world", "world", {"--scene", scene, "--time-scale", "0"})};
  ASSERT_TRUE(bg.WaitAll(60s)) << bg.output();

  // The same account as `mrtmp run` gives, assembled from the four reports.
  const json run = AssembleRun(bg, roles);
  const json& world = ProcessReport(run, "world");
  ExpectHealthyRun(run, {"r1", "r2"});
  EXPECT_EQ(world.at("scene").at("objects"), 9);
}

}  // namespace
}  // namespace mrtmp::test
