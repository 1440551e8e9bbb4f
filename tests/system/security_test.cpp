// DDS-Security (deploy/security) against a real world process that authenticates with its
// own certificate: only participants with a certificate of our CA read or write anything,
// and an agent's certificate speaks only for its own robot.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>
#include <vector>

#include "mrtmp/common/dds.h"
#include "mrtmp/common/domain_lock.h"
#include "mrtmp/common/error.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/process.h"
#include "mrtmp/msg/allocation.h"
#include "mrtmp/msg/allocationPubSubTypes.h"
#include "mrtmp/msg/run.h"
#include "mrtmp/msg/runPubSubTypes.h"
#include "test_support.h"
#include "world_peer.h"

namespace mrtmp::test {
namespace {

using namespace std::chrono_literals;

class SecureWorldTest : public ::testing::Test {
 protected:
  // Ours for r1 and r2, and another CA's (same identity names) for the intruder.
  static void SetUpTestSuite() {
    const std::string dir = FreshDir();
    ours_ = dir + "/pki";
    theirs_ = dir + "/other-pki";
    for (const auto& [robots, out] : {std::pair{"r1,r2", ours_}, std::pair{"r1", theirs_}}) {
      const Outcome made =
          RunCommand(Source("deploy/security/make-security.sh"), {"--robots", robots, out});
      ASSERT_EQ(made.status, 0) << made.output;
    }
  }

  void SetUp() override {
    domain_ = std::make_unique<DomainLock>(DomainLock::Acquire());
    bg_.Start("world", Bin("mrtmp-world"),
              {"--domain", std::to_string(domain_->id()), "--stay", "--time-scale", "0",
               "--security", ours_, "--report", dir_ + "/world.json", "--scene",
               Source("deploy/scenes/two_pandas_example.yaml")});
    ASSERT_TRUE(
        bg_.WaitFor([&] { return bg_.output().find("serving scene") != std::string::npos; }, 20s))
        << bg_.output();
  }
  void TearDown() override { bg_.supervisor().StopAll(10s); }

  // The world's report, after stopping it.
  nlohmann::json StopWorld() {
    bg_.supervisor().StopAll(10s);
    return ReadJson(dir_ + "/world.json");
  }

  static inline std::string ours_;
  static inline std::string theirs_;
  std::string dir_ = FreshDir();
  std::unique_ptr<DomainLock> domain_;
  Background bg_;
};

TEST_F(SecureWorldTest, OnlyParticipantsWithACertificateOfOurCaReadOrWrite) {
  Peer observer(domain_->id(), "watcher", msg::ROLE_TOOL, ours_, "observer");
  observer.ReadWorld();
  // Same name, same robot, but certified by another CA; and one with no security at all.
  Peer intruder(domain_->id(), "r1", msg::ROLE_AGENT, theirs_, "agent-r1");
  intruder.ReadWorld();
  Peer plain(domain_->id(), "r1", msg::ROLE_AGENT);
  plain.ReadWorld();
  dds::Writer<msg::TrajectoryCommandPubSubType> intruder_commands(
      *intruder.participant, topic::EXEC_COMMAND, intruder.identity);
  dds::Writer<msg::TrajectoryCommandPubSubType> plain_commands(*plain.participant,
                                                               topic::EXEC_COMMAND, plain.identity);

  // The control: a participant of ours gets the world's state.
  ASSERT_TRUE(
      observer.Wait([&] { return observer.object.size() == 6 && observer.robot.size() == 2; }, 20s))
      << bg_.output();
  // Authentication is retried about every second; give the others several tries.
  std::this_thread::sleep_for(3s);
  msg::TrajectoryCommand from_intruder = TurnJoint1(10, 0.3);
  msg::TrajectoryCommand from_plain = TurnJoint1(11, 0.3);
  intruder_commands.Write(from_intruder);
  plain_commands.Write(from_plain);
  std::this_thread::sleep_for(2s);

  for (Peer* outsider : {&intruder, &plain}) {
    std::lock_guard<std::mutex> lock(outsider->mutex);
    EXPECT_TRUE(outsider->object.empty());
    EXPECT_TRUE(outsider->robot.empty());
  }
  EXPECT_EQ(intruder_commands.matched(), 0);
  EXPECT_EQ(plain_commands.matched(), 0);
  std::lock_guard<std::mutex> lock(observer.mutex);
  EXPECT_EQ(observer.result.count(10), 0u);
  EXPECT_EQ(observer.result.count(11), 0u);
  EXPECT_EQ(observer.robot["r1"].positions()[0], 0.0) << "r1 moved";
  EXPECT_EQ(observer.robot["r1"].activity(), msg::ROBOT_IDLE);
}

TEST_F(SecureWorldTest, AnAgentsCertificatePublishesOnlyForItsOwnRobot) {
  Peer r1(domain_->id(), "r1", msg::ROLE_AGENT, ours_, "agent-r1");
  r1.ReadWorld();
  // Creating the writer is refused: not the allocator's assignments, not world state,
  // not commands in r2's name.
  EXPECT_THROW(dds::Writer<msg::AssignmentSetPubSubType>(*r1.participant, topic::ALLOC_ASSIGNMENT,
                                                         r1.identity),
               ConfigError);
  EXPECT_THROW(
      dds::Writer<msg::ObjectStatePubSubType>(*r1.participant, topic::WORLD_OBJECT, r1.identity),
      ConfigError);
  dds::Identity as_r2 = r1.identity;
  as_r2.sender = "r2";
  EXPECT_THROW(
      dds::Writer<msg::TrajectoryCommandPubSubType>(*r1.participant, topic::EXEC_COMMAND, as_r2),
      ConfigError);

  dds::Writer<msg::TrajectoryCommandPubSubType> own(*r1.participant, topic::EXEC_COMMAND,
                                                    r1.identity);
  ASSERT_TRUE(r1.Wait([&] { return own.matched() > 0 && r1.robot.size() == 2; }, 20s))
      << bg_.output();
  // Through its own writer, a command for r2 with a header naming r2: the world refuses it
  // at the door, since the writer's partition (bound to the certificate) is r1's.
  msg::TrajectoryCommand forged = TurnJoint1(20, 0.3);
  forged.robot_id("r2");
  forged.header().schema_version(msg::SCHEMA_VERSION);
  forged.header().role(msg::ROLE_AGENT);
  forged.header().sender("r2");
  ASSERT_TRUE(own.get()->write(&forged));
  msg::TrajectoryCommand good = TurnJoint1(21, 0.3);
  ASSERT_TRUE(own.Write(good));
  ASSERT_TRUE(r1.Wait([&] { return r1.result.count(21) > 0; }, 20s)) << bg_.output();
  {
    std::lock_guard<std::mutex> lock(r1.mutex);
    EXPECT_EQ(r1.result[21].status(), msg::EXEC_DONE) << r1.result[21].reason().to_string();
    EXPECT_EQ(r1.result.count(20), 0u);
    EXPECT_EQ(r1.robot["r2"].positions()[0], 0.0) << "r2 moved";
  }
  const nlohmann::json report = StopWorld();
  EXPECT_EQ(report["security"], ours_);
  EXPECT_EQ(report["received"]["samples"]["mrtmp/exec/command"]["accepted"], 1);
  EXPECT_EQ(report["received"]["samples"]["mrtmp/exec/command"]["rejected"], 1);
  EXPECT_NE(bg_.output().find("sender 'r2' is not its writer's partition 'r1'"), std::string::npos)
      << bg_.output();
}

// A participant made stopped (as every role's is) has its writers checked against the
// permissions only when it starts: a refused one fails Enable() as it fails making.
TEST_F(SecureWorldTest, AStoppedParticipantsRefusedWriterFailsItsStart) {
  CommonOptions common;
  common.domain_id = domain_->id();
  common.qos_profile = DefaultQosProfile();
  common.topic_qos = DefaultTopicQos();
  common.security_dir = ours_;
  dds::Participant::Options o = dds::ParticipantOptionsFor(common, "test-r1", "agent-r1");
  o.start_enabled = false;
  dds::Participant p(o);
  const dds::Identity r1{msg::SCHEMA_VERSION, msg::ROLE_AGENT, "r1", 1};
  dds::Writer<msg::AgentStatusPubSubType> own(p, topic::AGENT_STATUS, r1);
  dds::Writer<msg::AssignmentSetPubSubType> theirs(p, topic::ALLOC_ASSIGNMENT, r1);
  try {
    p.Enable();
    ADD_FAILURE() << "the allocator's assignments were not refused to agent-r1";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("may not publish"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(topic::ALLOC_ASSIGNMENT), std::string::npos) << e.what();
  }
}

TEST_F(SecureWorldTest, BadSecurityMaterialIsAConfigurationError) {
  const std::vector<std::string> world_args = {"--domain", std::to_string(domain_->id()), "--scene",
                                               Source("deploy/scenes/two_pandas_example.yaml")};
  auto world_with = [&](const std::string& security) {
    std::vector<std::string> args = world_args;
    args.push_back("--security");
    args.push_back(security);
    return RunCommand(Bin("mrtmp-world"), args, 30s);
  };
  // No material: the first missing file is named.
  const std::string empty = FreshDir();
  const Outcome missing = world_with(empty);
  EXPECT_EQ(missing.status, kExitUsage) << missing.output;
  EXPECT_NE(missing.output.find(empty + "/identity_ca.pem"), std::string::npos) << missing.output;
  // The world's certificate from another CA: Fast DDS refuses it, and the error says what
  // to check.
  const std::string mixed = FreshDir() + "/pki";
  std::filesystem::copy(ours_, mixed, std::filesystem::copy_options::recursive);
  for (const char* f : {"world.pem", "world.key"}) {
    std::filesystem::copy_file(theirs_ + "/" + f, mixed + "/" + f,
                               std::filesystem::copy_options::overwrite_existing);
  }
  const Outcome refused = world_with(mixed);
  EXPECT_EQ(refused.status, kExitUsage) << refused.output;
  EXPECT_NE(refused.output.find("DDS-Security refused this identity"), std::string::npos)
      << refused.output;
  const Outcome check = RunCommand(Source("deploy/security/make-security.sh"), {"--check", mixed});
  EXPECT_NE(check.status, 0);
  EXPECT_NE(check.output.find(mixed + "/world.pem: not a valid certificate of identity_ca.pem"),
            std::string::npos)
      << check.output;
}

}  // namespace
}  // namespace mrtmp::test
