// Bad input: a clear error naming file, field and value, a non-zero exit, nothing started.
#include <algorithm>
#include <filesystem>
#include <fstream>

#include <signal.h>

#include <gtest/gtest.h>

#include "test_support.h"

namespace mrtmp::test {
namespace {

using namespace std::chrono_literals;

std::string Write(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string ExampleWith(const std::string& from, const std::string& to) {
  std::ifstream in(Source("deploy/scenes/two_pandas_example.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

void ExpectRefused(const Outcome& out, const std::vector<std::string>& mentions) {
  EXPECT_EQ(out.status, 2) << out.output;
  for (const auto& m : mentions)
    EXPECT_NE(out.output.find(m), std::string::npos) << m << "\n" << out.output;
  // Nothing was started: no role wrote a line.
  EXPECT_EQ(out.output.find("world     |"), std::string::npos) << out.output;
}

TEST(BadInputTest, RunRefusesAnInvalidSceneBeforeStartingAnything) {
  const std::string dir = FreshDir();
  const std::string scene =
      Write(dir, "floating.yaml",
            ExampleWith("position: [0.08, -0.15, 0.81]", "position: [0.08, -0.15, 0.95]"));
  const Outcome out =
      RunCommand(Bin("mrtmp"), {"run", "--scene", scene, "--run-dir", dir + "/run"});
  ExpectRefused(out, {scene, "objects[1] ('t2').pose.position", "[0.08, -0.15, 0.95]", "floats"});
  EXPECT_FALSE(std::filesystem::exists(dir + "/run/report.json"));
}

TEST(BadInputTest, RunRefusesBadOptions) {
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--targets", "o1,zz"}),
                {"--targets", "targets[1] = zz", "no object"});
  ExpectRefused(
      RunCommand(Bin("mrtmp"), {"run", "--scene", Source("deploy/scenes/two_pandas_example.yaml"),
                                "--robots", "3"}),
      {"--robots", "defines its robots"});
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--objects", "100000"}), {"--objects"});
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--objects", "900"}), {"objects = 900", "fit"});
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--agents", "r1,r5"}), {"--agents", "r5"});
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--clutter", "2"}), {"--clutter"});
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--agents", "r1,r1"}),
                {"--agents", "r1", "listed twice"});
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--num-targets", "0"}),
                {"--num-targets", "between 1"});
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--objects", "3", "--num-targets", "4"}),
                {"--num-targets"});
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--launch-prefix", "r9=ip netns exec h2"}),
                {"--launch-prefix", "r9", "not world, allocator or a robot"});
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--launch-prefix", "r1"}),
                {"--launch-prefix[0]", "expected ROLE=COMMAND"});
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--restart", "agents,everyone"}),
                {"--restart", "everyone"});
  ExpectRefused(RunCommand(Bin("mrtmp"), {"add-targets", "t1"}),
                {"--domain", "add-targets needs the domain"});
}

TEST(BadInputTest, RunRefusesABrokenQosProfile) {
  const std::string dir = FreshDir();
  const std::string xml = Write(dir, "broken.xml", "<dds><profiles><participant profile_name=");
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--qos", xml}), {xml});
  const std::string other =
      Write(dir, "other.xml",
            "<?xml version=\"1.0\"?><dds xmlns=\"http://www.eprosima.com/XMLSchemas/"
            "fastRTPS_Profiles\"><profiles><participant profile_name=\"x\"><rtps/>"
            "</participant></profiles></dds>");
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--qos", other}), {other, "mrtmp.participant"});
}

// Profiles that would send packets out of every interface are refused before any
// participant exists (the network rule), by the launcher and by every role.
TEST(BadInputTest, ProfilesThatWouldLeaveTheHostAreRefused) {
  const std::string dir = FreshDir();
  const std::string head =
      "<?xml version=\"1.0\"?><dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">"
      "<profiles><participant profile_name=\"mrtmp.participant\"><rtps>";
  const std::string tail = "</rtps></participant></profiles></dds>";
  const std::string builtin = Write(dir, "builtin.xml", head + "<name>defaults</name>" + tail);
  ExpectRefused(RunCommand(Bin("mrtmp"), {"run", "--qos", builtin}),
                {builtin, "useBuiltinTransports = true", "every interface"});
  ExpectRefused(RunCommand(Bin("mrtmp-world"), {"--qos", builtin, "--scene",
                                                Source("deploy/scenes/two_pandas_example.yaml")}),
                {builtin, "useBuiltinTransports"});
  const std::string transports =
      "<useBuiltinTransports>false</useBuiltinTransports><userTransports><transport_id>udp</"
      "transport_id>"
      "</userTransports>";
  const std::string udp =
      "<transport_descriptors><transport_descriptor><transport_id>udp</transport_id>"
      "<type>UDPv4</type></transport_descriptor></transport_descriptors>";
  const std::string implicit_multicast =
      Write(dir, "implicit.xml",
            head.substr(0, head.find("<participant")) + udp +
                "<participant profile_name=\"mrtmp.participant\"><rtps>" + transports + tail);
  ExpectRefused(RunCommand(Bin("mrtmp-agent"), {"--qos", implicit_multicast, "--robot", "r1"}),
                {implicit_multicast, "metatrafficUnicastLocatorList", "multicast discovery"});
  const std::string explicit_multicast =
      Write(dir, "explicit.xml",
            head.substr(0, head.find("<participant")) + udp +
                "<participant profile_name=\"mrtmp.participant\"><rtps>" + transports +
                "<builtin><metatrafficMulticastLocatorList><locator><udpv4><address>239.255.0.1</"
                "address></udpv4>"
                "</locator></metatrafficMulticastLocatorList></builtin>" +
                tail);
  ExpectRefused(RunCommand(Bin("mrtmp-allocator"), {"--qos", explicit_multicast}),
                {explicit_multicast, "metatrafficMulticastLocatorList", "239.255.0.1"});
}

TEST(BadInputTest, SceneCheckNamesFileFieldAndValue) {
  const std::string dir = FreshDir();
  struct Case {
    std::string name, text;
    std::vector<std::string> mentions;
  };
  const std::vector<Case> cases = {
      {"syntax.yaml", "mrtmp_scene: 1\nobjects: [\n", {"not valid YAML", "line"}},
      {"typo.yaml",
       ExampleWith("thickness: 0.05", "thicknes: 0.05"),
       {"table.thicknes", "unknown field"}},
      {"nan.yaml",
       ExampleWith("radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.05",
                   "radius: .nan, height: 0.12, mass: 0.2, pose: {position: [-0.05"),
       {"objects[0].radius = .nan", "finite"}},
      {"dup.yaml", ExampleWith("{id: o2,", "{id: o1,"), {"objects[3].id = o1", "duplicate"}},
      {"overlap.yaml",
       ExampleWith("position: [-0.16, 0.08, 0.81]", "position: [-0.07, 0.10, 0.81]"),
       {"objects[0] ('t1')", "overlaps object 'o1'"}},
      {"off.yaml",
       ExampleWith("position: [0.16, -0.24, 0.81]", "position: [0.16, -0.49, 0.81]"),
       {"objects[5] ('o4').pose.position", "off the table"}},
      {"target.yaml",
       ExampleWith("targets: [t1, t2]", "targets: [t1, t9]"),
       {"targets[1] = t9", "unknown target"}},
      {"size.yaml",
       ExampleWith("size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [-0.14",
                   "size: [0.055, -1, 0.12], mass: 0.2, pose: {position: [-0.14"),
       {"objects[3].size[1] = -1", "positive"}},
      {"urdf.yaml",
       ExampleWith("description: mrtmp://robots/panda.urdf  # mrtmp:// is the data directory",
                   "description: nowhere/arm.urdf"),
       {"robots[0] ('r1').description = nowhere/arm.urdf", "not found"}},
      {"sphere.yaml",
       "world:\n  collision_objects:\n    - id: ball\n      primitives: [{type: sphere, "
       "dimensions: [0.1]}]\n"
       "      primitive_poses: [{position: [0, 0, 0], orientation: [0, 0, 0, 1]}]\n",
       {"world.collision_objects[0].primitives[0].type = sphere", "unsupported"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = Write(dir, c.name, c.text);
    const Outcome out = RunCommand(Bin("mrtmp"), {"scene", "check", path});
    EXPECT_EQ(out.status, 2) << out.output;
    EXPECT_NE(out.output.find(path), std::string::npos) << out.output;
    for (const auto& m : c.mentions)
      EXPECT_NE(out.output.find(m), std::string::npos) << m << "\n" << out.output;
  }
  const Outcome good =
      RunCommand(Bin("mrtmp"), {"scene", "check", Source("deploy/scenes/two_pandas_example.yaml")});
  EXPECT_EQ(good.status, 0) << good.output;
  EXPECT_NE(good.output.find("is valid: 6 objects"), std::string::npos) << good.output;
  // --reach: the feasibility oracle's verdict for each target and robot.
  const Outcome reach = RunCommand(
      Bin("mrtmp"), {"scene", "check", "--reach", Source("deploy/scenes/two_pandas_example.yaml")});
  EXPECT_EQ(reach.status, 0) << reach.output;
  EXPECT_NE(reach.output.find("reach t1: feasible (r1 at "), std::string::npos) << reach.output;
  EXPECT_NE(reach.output.find("reach t2: feasible ("), std::string::npos) << reach.output;
}

TEST(BadInputTest, RolesRefuseBadArguments) {
  const std::string dir = FreshDir();
  ExpectRefused(RunCommand(Bin("mrtmp-world"), {"--scene", dir + "/none.yaml"}), {"none.yaml"});
  ExpectRefused(
      RunCommand(Bin("mrtmp-world"), {"--scene", Source("deploy/scenes/two_pandas_example.yaml"),
                                      "--log-level", "loud"}),
      {"--log-level", "loud"});
  ExpectRefused(RunCommand(Bin("mrtmp-agent"), {}), {"--robot"});
  ExpectRefused(RunCommand(Bin("mrtmp-allocator"), {"--domain", "500"}), {"--domain"});
}

TEST(BadInputTest, AgentOfARobotNotInTheSceneExitsWithTheReason) {
  const DomainLock domain = DomainLock::Acquire();
  const std::string d = std::to_string(domain.id());
  Background bg;
  bg.Start("world", Bin("mrtmp-world"),
           {"--domain", d, "--stay", "--scene", Source("deploy/scenes/two_pandas_example.yaml")});
  const std::size_t agent =
      bg.Start("agent", Bin("mrtmp-agent"), {"--domain", d, "--robot", "r9", "--wait", "20"});
  ASSERT_TRUE(bg.WaitFor([&] { return !bg.child(agent).running; }, 30s)) << bg.output();
  EXPECT_EQ(bg.child(agent).status(), 2);
  EXPECT_NE(bg.output().find("scene 'two_pandas_example' has no robot 'r9' (robots: r1, r2)"),
            std::string::npos)
      << bg.output();
}

TEST(BadInputTest, ARunWhoseReportCannotBeWrittenFails) {
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  std::vector<std::string> args = RunArgs(domain, dir, 120s);
  const std::string report = "/proc/mrtmp-no-such-dir/report.json";  // unwritable, even as root
  *(std::find(args.begin(), args.end(), "--report") + 1) = report;
  const Outcome out = RunCommand(Bin("mrtmp"), args, 180s);
  EXPECT_EQ(out.status, 1) << out.output;
  EXPECT_NE(out.output.find("its report could not be written to " + report), std::string::npos)
      << out.output;
  EXPECT_NE(out.output.find("targets picked 2/2"), std::string::npos)
      << "the table is still printed\n" << out.output;
}

TEST(BadInputTest, AgentGivesUpWhenTheAllocatorIsGone) {
  const DomainLock domain = DomainLock::Acquire();
  const std::string d = std::to_string(domain.id());
  Background bg;
  bg.Start("world", Bin("mrtmp-world"),
           {"--domain", d, "--stay", "--scene", Source("deploy/scenes/two_pandas_example.yaml")});
  const std::size_t allocator =
      bg.Start("allocator", Bin("mrtmp-allocator"), {"--domain", d, "--agent-wait", "60"});
  const std::size_t agent =
      bg.Start("agent", Bin("mrtmp-agent"), {"--domain", d, "--robot", "r1", "--wait", "2"});
  ASSERT_TRUE(bg.WaitFor(
      [&] {
        return bg.output().find("[agent r1] have the whole scene") != std::string::npos &&
               bg.output().find("[agent r1] the allocator is here") != std::string::npos;
      },
      20s))
      << bg.output();
  ::kill(bg.child(allocator).pid, SIGKILL);  // no goodbye: only the liveliness lease tells
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_TRUE(bg.WaitFor([&] { return !bg.child(agent).running; }, 15s)) << bg.output();
  EXPECT_EQ(bg.child(agent).status(), 1);
  EXPECT_NE(bg.output().find("the allocator is gone"), std::string::npos) << bg.output();
  EXPECT_NE(bg.output().find("the allocator has been gone for 2 s"), std::string::npos)
      << bg.output();
  // Lease (2 s) plus the agent's patience (2 s), with room for a loaded machine.
  EXPECT_LT(std::chrono::steady_clock::now() - killed,
            std::chrono::duration<double>(10.0 * TimeScale()));
  // The world keeps serving, waiting for an allocator.
  EXPECT_TRUE(bg.child(0).running);
}

TEST(BadInputTest, AgentWithoutWorldGivesUp) {
  const DomainLock domain = DomainLock::Acquire();
  const Outcome out = RunCommand(Bin("mrtmp-agent"), {"--domain", std::to_string(domain.id()),
                                                      "--robot", "r1", "--wait", "1"});
  EXPECT_EQ(out.status, 1) << out.output;
  EXPECT_NE(out.output.find("no world on domain " + std::to_string(domain.id()) + " within 1 s"),
            std::string::npos)
      << out.output;
}

TEST(QosProfileTest, MultihostProfileCreatesAParticipant) {
  // In this namespace the discovery server is unreachable: the agent must start (the
  // profile is valid), find no world and say so.
  const DomainLock domain = DomainLock::Acquire();
  const Outcome out =
      RunCommand(Bin("mrtmp-agent"), {"--domain", std::to_string(domain.id()), "--robot", "r1",
                                      "--wait", "1", "--qos", Source("deploy/qos/multihost.xml")});
  EXPECT_EQ(out.status, 1) << out.output;
  EXPECT_NE(out.output.find("no world on domain"), std::string::npos) << out.output;
}

}  // namespace
}  // namespace mrtmp::test
