// A run across hosts: the world, the allocator and each agent in a network namespace of
// its own, joined by a bridge, discovery through a discovery server over the veths. Once
// started by `mrtmp run --deployment`, once from the systemd units `mrtmp deploy units`
// writes. Needs root (ip netns); skipped otherwise.
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "mrtmp/common/scene.h"
#include "netns_hosts.h"
#include "test_support.h"

namespace mrtmp::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;

// Host i runs roles[i - 1]; the discovery server runs on host 1.
const std::vector<std::pair<std::string, std::string>> kHosts = {
    {"table", "world"}, {"office", "allocator"}, {"left", "agent r1"}, {"right", "agent r2"}};

std::string Namespace() { return fs::read_symlink("/proc/self/ns/net").string(); }

// The ExecStart words of a unit, with %i as `instance` (the units hold plain words only).
std::vector<std::string> ExecStart(const std::string& unit_file, const std::string& instance) {
  std::ifstream in(unit_file);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("ExecStart=", 0) != 0) continue;
    std::vector<std::string> words;
    std::istringstream split(line.substr(10));
    for (std::string w; split >> w;) {
      for (std::size_t at; (at = w.find("%i")) != std::string::npos;) w.replace(at, 2, instance);
      words.push_back(w);
    }
    return words;
  }
  ADD_FAILURE() << unit_file << " has no ExecStart";
  return {};
}

TEST(DeploymentTest, ARunAcrossFourHostsPicksEveryTarget) {
  if (!CanMakeHosts()) GTEST_SKIP() << "namespace hosts need root";
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  const Hosts hosts(4, "md");
  const std::string file = dir + "/hosts.yaml";
  std::ofstream(file) << DeploymentYaml(hosts, kHosts);
  std::vector<std::string> args = RunArgs(domain, dir, 150s);
  args.insert(args.end(), {"--deployment", file, "--scene",
                           Source("tests/system/scenes/middle_pair.yaml"), "--time-scale", "4"});
  const Outcome out = RunCommand(Bin("mrtmp"), args, 180s);
  ASSERT_EQ(out.status, 0) << out.output;
  EXPECT_NE(out.output.find("discovery server on host table at 10.231.0.1:11811"),
            std::string::npos)
      << out.output;

  const json run = ReadJson(dir + "/report.json");
  ExpectHealthyRun(run, {"r1", "r2"});
  EXPECT_EQ(run.at("deployment").at("hosts").size(), 4u);
  // Each role ran on its host: a network stack of its own, not the launcher's.
  std::set<std::string> stacks;
  for (const auto& p : run.at("processes")) {
    const std::string name = p.at("name");
    const auto host =
        std::find_if(kHosts.begin(), kHosts.end(), [&](const auto& h) { return h.second == name; });
    ASSERT_NE(host, kHosts.end()) << name;
    EXPECT_EQ(p.at("host"), host->first) << name;
    stacks.insert(p.at("report").at("network_namespace").get<std::string>());
    EXPECT_EQ(p.at("report").at("qos_profile"), dir + "/multihost.xml") << name;
  }
  EXPECT_EQ(stacks.size(), 4u);
  EXPECT_EQ(stacks.count(Namespace()), 0u);
}

// Two work cells, each cell's pair of agents on a host of its own, the world and the
// allocator on theirs: every target is picked, each cell simulated apart, and each agent,
// across the hosts, reads its own cell's arm states only.
TEST(DeploymentTest, TwoWorkCellsOnHostsOfTheirOwnPickEveryTarget) {
  if (!CanMakeHosts()) GTEST_SKIP() << "namespace hosts need root";
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  const std::string scene_file = dir + "/cells.yaml";
  const Outcome generated =
      RunCommand(Bin("mrtmp"), {"scene", "generate", "--cells", "2", "--objects", "6",
                                "--num-targets", "1", "--seed", "3", "-o", scene_file});
  ASSERT_EQ(generated.status, 0) << generated.output;
  const std::vector<std::pair<std::string, std::string>> roles = {{"table", "world"},
                                                                  {"office", "allocator"},
                                                                  {"cella", "agent r1, agent r2"},
                                                                  {"cellb", "agent r3, agent r4"}};
  const Hosts hosts(4, "mc");
  const std::string file = dir + "/hosts.yaml";
  std::ofstream(file) << DeploymentYaml(hosts, roles);
  std::vector<std::string> args = RunArgs(domain, dir, 200s);
  args.insert(args.end(), {"--deployment", file, "--scene", scene_file, "--time-scale", "4"});
  const Outcome out = RunCommand(Bin("mrtmp"), args, 240s);
  ASSERT_EQ(out.status, 0) << out.output;

  const json run = ReadJson(dir + "/report.json");
  ExpectHealthyRun(run, {"r1", "r2", "r3", "r4"});
  ASSERT_EQ(run.at("scene").at("targets").size(), 2u);
  const std::map<std::string, std::string> host_of = {
      {"world", "table"},    {"allocator", "office"}, {"agent r1", "cella"},
      {"agent r2", "cella"}, {"agent r3", "cellb"},   {"agent r4", "cellb"}};
  std::set<std::string> stacks;
  for (const auto& p : run.at("processes")) {
    const std::string name = p.at("name");
    ASSERT_TRUE(host_of.count(name)) << name;
    EXPECT_EQ(p.at("host"), host_of.at(name)) << name;
    stacks.insert(p.at("report").at("network_namespace").get<std::string>());
  }
  EXPECT_EQ(stacks.size(), 4u);
  EXPECT_EQ(ProcessReport(run, "world").at("simulation").at("systems"),
            json::parse(R"([["cell1"], ["cell2"]])"));
  const Scene scene = LoadScene(scene_file);
  ExpectAgentsReadTheirOwnCellOnly(run, scene, {"r1", "r2", "r3", "r4"});
}

TEST(DeploymentTest, TheSystemdUnitsRunTheRolesOnTheirHosts) {
  if (!CanMakeHosts()) GTEST_SKIP() << "namespace hosts need root";
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  const Hosts hosts(4, "mu");
  const std::string config = dir + "/etc", state = dir + "/state", units = dir + "/units";
  fs::create_directories(config);
  fs::create_directories(state);
  const std::string file = dir + "/hosts.yaml";
  std::ofstream(file) << DeploymentYaml(
      hosts, kHosts,
      fmt::format("domain: {}\nscene: {}\npaths: {{bin_dir: {}, config_dir: {}, "
                  "state_dir: {}}}\nargs: {{world: [--time-scale, \"4\"]}}\n",
                  domain.id(), Source("tests/system/scenes/middle_pair.yaml"),
                  fs::path(Bin("mrtmp")).parent_path().string(), config, state));
  const Outcome written = RunCommand(Bin("mrtmp"), {"deploy", "units", file, "-o", units});
  ASSERT_EQ(written.status, 0) << written.output;

  // systemd's own check of every unit (the agent template as r1's instance).
  fs::copy_file(units + "/left/mrtmp-agent@.service", dir + "/mrtmp-agent@r1.service");
  const Outcome verified = RunCommand(
      "/usr/bin/systemd-analyze",
      {"verify", units + "/table/mrtmp-discovery.service", units + "/table/mrtmp-world.service",
       units + "/office/mrtmp-allocator.service", dir + "/mrtmp-agent@r1.service"});
  EXPECT_EQ(verified.status, 0) << verified.output;

  // What install.sh does before it enables the units: the profile and the scene in place.
  fs::copy_file(units + "/table/multihost.xml", config + "/multihost.xml");
  fs::copy_file(units + "/table/scene.yaml", config + "/scene.yaml");
  // Each unit's command on its host.
  Background bg;
  const auto on = [&](int host, const std::string& name, const std::string& unit,
                      const std::string& instance) {
    std::vector<std::string> a = {"netns", "exec", hosts.Ns(host)};
    for (auto& w : ExecStart(units + "/" + unit, instance)) a.push_back(w);
    return bg.Start(name, "/usr/sbin/ip", a);
  };
  const std::size_t discovery = on(1, "discovery", "table/mrtmp-discovery.service", "");
  const std::vector<StartedRole> roles = {
      {"world", on(1, "world", "table/mrtmp-world.service", ""), state + "/world.json"},
      {"allocator", on(2, "allocator", "office/mrtmp-allocator.service", ""),
       state + "/allocator.json"},
      {"agent r1", on(3, "agent r1", "left/mrtmp-agent@.service", "r1"), state + "/agent-r1.json"},
      {"agent r2", on(4, "agent r2", "right/mrtmp-agent@.service", "r2"),
       state + "/agent-r2.json"}};
  const bool ended = bg.WaitFor(
      [&] {
        return std::none_of(roles.begin(), roles.end(),
                            [&](const StartedRole& r) { return bg.child(r.index).running; });
      },
      150s);
  EXPECT_TRUE(bg.child(discovery).running) << "the discovery server serves until stopped";
  bg.supervisor().StopAll(2000ms);
  ASSERT_TRUE(ended) << bg.output();
  const json run = AssembleRun(bg, roles);
  ExpectHealthyRun(run, {"r1", "r2"});
  std::set<std::string> stacks;
  for (const auto& p : run.at("processes"))
    stacks.insert(p.at("report").at("network_namespace").get<std::string>());
  EXPECT_EQ(stacks.size(), 4u);
}

}  // namespace
}  // namespace mrtmp::test
