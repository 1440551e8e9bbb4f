#include "mrtmp/deploy/deployment.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "scratch_dir.h"
#include "mrtmp/common/dds.h"
#include "mrtmp/common/error.h"
#include "mrtmp/common/paths.h"

namespace mrtmp::deploy {
namespace {

namespace fs = std::filesystem;

std::string Example() { return (DataDir() / "hosts" / "example.yaml").string(); }

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = test::ScratchPath(name);
  std::ofstream(path) << text;
  return path;
}

TEST(DeploymentTest, TheExampleNamesEveryRolesHost) {
  const Deployment d = LoadDeployment(Example());
  ASSERT_EQ(d.hosts.size(), 3u);
  EXPECT_EQ(d.discovery_host, "table");
  EXPECT_EQ(d.discovery_port, 11811);
  EXPECT_EQ(d.HostOf("world")->name, "table");
  EXPECT_EQ(d.HostOf("allocator")->name, "table");
  EXPECT_EQ(d.HostOf("agent r2")->address, "192.168.10.3");
  EXPECT_EQ(d.HostOf("agent r3"), nullptr);
  EXPECT_EQ(d.Agents(), (std::vector<std::string>{"r1", "r2"}));
  EXPECT_EQ(d.Host("left").exec, (std::vector<std::string>{"ssh", "left"}));
  EXPECT_TRUE(fs::exists(d.scene)) << d.scene;
}

struct Bad {
  std::string why;
  std::string yaml;
  std::string field;  // in the error
  std::string value;  // in the error
};

TEST(DeploymentTest, BadFilesNameTheFieldAndTheValue) {
  const std::string hosts =
      "hosts:\n"
      "  - {name: a, address: 10.0.0.1, roles: [world, allocator, agent r1]}\n";
  const std::vector<Bad> cases = {
      {"unknown key", "discovery: {host: a}\nhostz: []\n" + hosts, "hostz", ""},
      {"no discovery", hosts, "discovery", ""},
      {"discovery host unknown", "discovery: {host: b}\n" + hosts, "discovery.host", "b"},
      {"port out of range", "discovery: {host: a, port: 80}\n" + hosts, "discovery.port", "80"},
      {"bad address",
       "discovery: {host: a}\nhosts:\n  - {name: a, address: 10.0.0, roles: [world, allocator, "
       "agent r1]}\n",
       "hosts[0].address", "10.0.0"},
      {"bad role",
       "discovery: {host: a}\nhosts:\n  - {name: a, address: 10.0.0.1, roles: [world, allocator, "
       "agnt r2]}\n",
       "hosts[0].roles[2]", "agnt r2"},
      {"role twice",
       "discovery: {host: a}\n" + hosts + "  - {name: b, address: 10.0.0.2, roles: [world]}\n",
       "hosts[1].roles[0]", "world"},
      {"host name twice",
       "discovery: {host: a}\n" + hosts + "  - {name: a, address: 10.0.0.2, roles: [agent r2]}\n",
       "hosts[1].name", "a"},
      {"no allocator",
       "discovery: {host: a}\nhosts:\n  - {name: a, address: 10.0.0.1, roles: [world]}\n", "hosts",
       ""},
      {"domain", "domain: 300\ndiscovery: {host: a}\n" + hosts, "domain", "300"},
      {"roles not a list",
       "discovery: {host: a}\nhosts:\n  - {name: a, address: 10.0.0.1, roles: world}\n",
       "hosts[0].roles", "world"},
      {"host name escaping the output directory",
       "discovery: {host: ..}\nhosts:\n  - {name: .., address: 10.0.0.1, roles: [world, "
       "allocator, agent r1]}\n",
       "hosts[0].name", ".."},
      {"relative path", "discovery: {host: a}\npaths: {bin_dir: bin}\n" + hosts, "paths.bin_dir",
       "bin"},
      {"no agent",
       "discovery: {host: a}\nhosts:\n  - {name: a, address: 10.0.0.1, roles: [world, "
       "allocator]}\n",
       "hosts", ""},
  };
  for (const auto& c : cases) {
    const std::string path = Write("deployment.yaml", c.yaml);
    try {
      LoadDeployment(path);
      ADD_FAILURE() << c.why << ": accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.source(), path) << c.why;
      EXPECT_NE(e.field().find(c.field), std::string::npos) << c.why << ": " << e.what();
      EXPECT_NE(e.value().find(c.value), std::string::npos) << c.why << ": " << e.what();
    }
  }
}

TEST(DeploymentTest, TheProfileFindsTheDiscoveryServerAndPassesTheNetworkRule) {
  const Deployment d = LoadDeployment(Example());
  const std::string xml = MultihostProfile(d);
  EXPECT_NE(xml.find("<address>192.168.10.1</address><port>11811</port>"), std::string::npos);
  EXPECT_EQ(xml.find("<address>10.203.1.1</address>"), std::string::npos);
  // No built-in transports, no multicast: what every role checks before it starts.
  EXPECT_NO_THROW(dds::CheckProfiles(Write("multihost.xml", xml), DefaultTopicQos().string()));
  EXPECT_EQ(DiscoveryServerCommand(d),
            (std::vector<std::string>{"/usr/bin/fast-discovery-server", "-i", "0", "-l",
                                      "192.168.10.1", "-p", "11811"}));
  EXPECT_THROW(MultihostProfile(d, "<dds/>", "broken.xml"), ConfigError);
}

TEST(DeploymentTest, EachHostGetsTheUnitsOfItsRoles) {
  const Deployment d = LoadDeployment(Example());
  const auto files = SystemdUnits(d, "<profile/>");
  std::vector<std::string> names;
  for (const auto& [path, text] : files) names.push_back(path);
  EXPECT_EQ(names, (std::vector<std::string>{"left/install.sh", "left/mrtmp-agent@.service",
                                             "left/multihost.xml", "right/install.sh",
                                             "right/mrtmp-agent@.service", "right/multihost.xml",
                                             "table/install.sh", "table/mrtmp-allocator.service",
                                             "table/mrtmp-discovery.service",
                                             "table/mrtmp-world.service", "table/multihost.xml"}));
  const std::string& world = files.at("table/mrtmp-world.service");
  EXPECT_NE(world.find("ExecStart=/usr/local/bin/mrtmp-world --domain 0 --qos "
                       "/etc/mrtmp/multihost.xml --scene /etc/mrtmp/scene.yaml --journal "
                       "/var/lib/mrtmp/world.journal --report /var/lib/mrtmp/world.json "
                       "--time-scale 1\n"),
            std::string::npos)
      << world;
  EXPECT_NE(world.find("Restart=on-abnormal"), std::string::npos);
  EXPECT_NE(world.find("After=network-online.target mrtmp-discovery.service"), std::string::npos);
  EXPECT_NE(files.at("left/mrtmp-agent@.service")
                .find("--robot %i --report /var/lib/mrtmp/agent-%i.json"),
            std::string::npos);
  EXPECT_NE(files.at("left/install.sh").find("systemctl enable --now mrtmp-agent@r1.service\n"),
            std::string::npos);
  // A restarted world or allocator goes on from its journal; a new deployment does not.
  EXPECT_NE(files.at("table/install.sh")
                .find("rm -f /var/lib/mrtmp/world.journal /var/lib/mrtmp/allocator.journal\n"),
            std::string::npos);
  // An agent that came up before the world gave up waiting (exit 1): it tries again.
  EXPECT_NE(files.at("left/mrtmp-agent@.service")
                .find("Restart=on-failure\nRestartPreventExitStatus=2\n"),
            std::string::npos);
  EXPECT_NE(files.at("table/install.sh")
                .find("enable --now mrtmp-discovery.service mrtmp-world.service "
                      "mrtmp-allocator.service\n"),
            std::string::npos);
  EXPECT_EQ(files.at("right/multihost.xml"), "<profile/>");
}

TEST(DeploymentTest, APathSystemdWouldSplitIsRefused) {
  Deployment d = LoadDeployment(Example());
  d.paths.state_dir = "/var/lib/my mrtmp";
  EXPECT_THROW(SystemdUnits(d, ""), ConfigError);
}

}  // namespace
}  // namespace mrtmp::deploy
