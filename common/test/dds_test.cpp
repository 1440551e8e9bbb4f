// The DDS helpers against real Fast DDS participants (run in a private network namespace).
#include "mrtmp/common/dds.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <map>
#include <mutex>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "mrtmp/common/domain_lock.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/msg/allocation.h"
#include "mrtmp/msg/allocationPubSubTypes.h"
#include "mrtmp/msg/run.h"
#include "mrtmp/msg/runPubSubTypes.h"
#include "mrtmp/msg/topic_list.h"
#include "mrtmp/msg/topics.h"

namespace mrtmp::dds {
namespace {

using namespace std::chrono_literals;

template <class Pred>
bool WaitUntil(Pred pred, std::chrono::milliseconds timeout = 10s) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return pred();
}

// A payload the generated decoder throws on (here an unknown encapsulation) is dropped and
// counted instead of throwing into Fast DDS; a good one still decodes.
TEST(HardenedTypeTest, AnUndecodablePayloadIsDroppedAndCounted) {
  HardenedType<msg::AgentStatusPubSubType> type;
  msg::AgentStatus out;
  eprosima::fastrtps::rtps::SerializedPayload_t bad(64);
  const unsigned char garbage[] = {0x7f, 0x7f, 0x00, 0x00, 0xff, 0xff, 0xff, 0xff};
  std::memcpy(bad.data, garbage, sizeof(garbage));
  bad.length = sizeof(garbage);
  const std::uint64_t before = UndecodableSamples();
  EXPECT_FALSE(type.deserialize(&bad, &out));
  EXPECT_EQ(UndecodableSamples(), before + 1);

  msg::AgentStatus in;
  in.robot_id("r1");
  eprosima::fastrtps::rtps::SerializedPayload_t good(type.getSerializedSizeProvider(&in)());
  ASSERT_TRUE(type.serialize(&in, &good));
  ASSERT_TRUE(type.deserialize(&good, &out));
  EXPECT_EQ(out.robot_id(), "r1");
  EXPECT_EQ(UndecodableSamples(), before + 1);
}

class DdsTest : public ::testing::Test {
 protected:
  Participant::Options Options(const std::string& name) const {
    Participant::Options o;
    o.domain_id = domain_.id();
    o.profiles_file = DefaultQosProfile().string();
    o.topic_profiles_file = DefaultTopicQos().string();
    o.name = name;
    return o;
  }
  Identity Agent(const std::string& robot, std::uint16_t schema = msg::SCHEMA_VERSION) const {
    return {schema, msg::ROLE_AGENT, robot, 7};
  }
  DomainLock domain_ = DomainLock::Acquire();
};

TEST_F(DdsTest, AnnouncesOnlyLoopbackAndSharedMemoryLocators) {
  Participant a(Options("a"));
  Participant b(Options("b"));
  ASSERT_TRUE(WaitUntil([&] { return b.Peers().size() == 1; }));
  const PeerInfo peer = b.Peers().front();
  EXPECT_EQ(peer.name, "a");
  // No multicast anywhere; every unicast locator is SHM or 127.x.
  EXPECT_TRUE(peer.metatraffic_multicast.empty());
  EXPECT_TRUE(peer.default_multicast.empty());
  ASSERT_FALSE(peer.metatraffic_unicast.empty());
  ASSERT_FALSE(peer.default_unicast.empty());
  bool has_shm = false;
  for (const auto* list : {&peer.metatraffic_unicast, &peer.default_unicast}) {
    for (const auto& l : *list) {
      EXPECT_TRUE(IsLoopbackOrShm(l)) << l;
      has_shm |= l.rfind("SHM:", 0) == 0;
    }
  }
  EXPECT_TRUE(has_shm) << "user data should be able to go over shared memory";
}

// Over shared memory each participant has an id of its own (ParticipantIdLock), and with
// it the ports of its own that its peers write to; a participant that left cleanly frees
// its id.
TEST_F(DdsTest, ParticipantsOverSharedMemoryTakeIdsAndPortsOfTheirOwn) {
  const auto id_of = [](const Participant& p) {
    return p.get()->get_qos().wire_protocol().participant_id;
  };
  // What a peer writes user data to: the RTPS port of that id (7400 + 250 d + 11 + 2 id).
  const auto shm_port_seen = [](const Participant& by, const std::string& name) {
    for (const auto& peer : by.Peers()) {
      if (peer.name != name) continue;
      for (const auto& l : peer.default_unicast) {
        if (l.rfind("SHM:", 0) == 0) return std::stoi(l.substr(l.rfind(':') + 1));
      }
    }
    return -1;
  };
  const auto port_of = [&](int id) { return 7411 + 250 * domain_.id() + 2 * id; };
  Participant a(Options("a"));
  int b_id = -1;
  {
    Participant b(Options("b"));
    b_id = id_of(b);
    EXPECT_GE(id_of(a), 0);
    EXPECT_GE(b_id, 0);
    EXPECT_NE(id_of(a), b_id);
    ASSERT_TRUE(WaitUntil([&] { return shm_port_seen(a, "b") > 0; }));
    EXPECT_EQ(shm_port_seen(a, "b"), port_of(b_id));
    ASSERT_TRUE(WaitUntil([&] { return shm_port_seen(b, "a") > 0; }));
    EXPECT_EQ(shm_port_seen(b, "a"), port_of(id_of(a)));
  }
  Participant c(Options("c"));
  EXPECT_EQ(id_of(c), b_id);
  ASSERT_TRUE(WaitUntil([&] { return shm_port_seen(a, "c") > 0; }));
  EXPECT_EQ(shm_port_seen(a, "c"), port_of(b_id));
}

// A peer that lost this participant and found it again asks it, in its own participant
// user data, to announce its endpoints again (Watch in dds.cpp): once per request.
TEST_F(DdsTest, AParticipantAnnouncesItsEndpointsAgainWhenAPeerThatLostItAsks) {
  Participant a(Options("a"));
  Participant b(Options("b"));
  ASSERT_TRUE(WaitUntil([&] { return a.Peers().size() == 1 && b.Peers().size() == 1; }));
  const PeerInfo b_seen = a.Peers().front();
  EXPECT_EQ(b_seen.discoveries, 1);
  EXPECT_EQ(b_seen.losses, 0);
  const std::string a_prefix = b.Peers().front().guid_prefix;
  const auto ask = [&](const std::string& data) {
    fdds::DomainParticipantQos qos;
    b.get()->get_qos(qos);
    qos.user_data().data_vec(
        std::vector<eprosima::fastrtps::rtps::octet>(data.begin(), data.end()));
    ASSERT_EQ(b.get()->set_qos(qos), eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  };
  ask("other user data");
  ask("mrtmp-resync;01.0f.00.00.00.00.00.00.00.00.00.00=1");  // another participant's request
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(a.resyncs_answered(), 0);
  ask("mrtmp-resync;" + a_prefix + "=1");
  EXPECT_TRUE(WaitUntil([&] { return a.resyncs_answered() == 1; }));
  ask("mrtmp-resync;01.0f.00.00.00.00.00.00.00.00.00.00=3;" + a_prefix + "=1");
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(a.resyncs_answered(), 1) << "a request answered is not answered again";
  ask("mrtmp-resync;" + a_prefix + "=2");
  EXPECT_TRUE(WaitUntil([&] { return a.resyncs_answered() == 2; }));
  EXPECT_EQ(b.resyncs_answered(), 0);
}

TEST_F(DdsTest, EveryTopicHasItsQosProfiles) {
  const std::vector<std::string> all(std::begin(topic::kAll), std::end(topic::kAll));
  EXPECT_EQ(all.size(), 18u);
  EXPECT_NO_THROW(CheckProfiles(DefaultQosProfile().string(), DefaultTopicQos().string(), all));
  try {
    CheckProfiles(DefaultQosProfile().string(), DefaultTopicQos().string(),
                  {"mrtmp/no/such/topic"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.value(), "mrtmp/no/such/topic");
    EXPECT_EQ(e.source(), DefaultTopicQos().string());
  }
}

TEST_F(DdsTest, LocatorClassification) {
  EXPECT_TRUE(IsLoopbackOrShm("UDPv4:[127.0.0.1]:7411"));
  EXPECT_TRUE(IsLoopbackOrShm("SHM:[_]:7413"));
  EXPECT_FALSE(IsLoopbackOrShm("UDPv4:[192.0.2.2]:7411"));
  EXPECT_FALSE(IsLoopbackOrShm("UDPv4:[239.255.0.1]:7400"));
}

TEST_F(DdsTest, MissingProfilesAreConfigErrors) {
  Participant::Options o = Options("x");
  o.profiles_file = "/nonexistent/profile.xml";
  EXPECT_THROW(Participant p(o), ConfigError);
  o = Options("x");
  o.profile = "no.such.profile";
  try {
    Participant p(o);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.value(), "no.such.profile");
  }
  Participant p(Options("x"));
  EXPECT_THROW((Writer<msg::AgentStatusPubSubType>(p, "no/such/topic", Agent("r1"))), ConfigError);
}

TEST_F(DdsTest, WriterStampsHeaderAndLateReaderGetsState) {
  Participant w(Options("writer"));
  Writer<msg::AgentStatusPubSubType> writer(w, topic::AGENT_STATUS, Agent("r1"));
  msg::AgentStatus status;
  status.robot_id("r1");
  status.activity(msg::AGENT_READY);
  ASSERT_TRUE(writer.Write(status));

  // The reader joins after the write: TRANSIENT_LOCAL hands it the current state.
  Participant r(Options("reader"));
  std::mutex m;
  std::vector<msg::AgentStatus> got;
  Reader<msg::AgentStatusPubSubType> reader(r, topic::AGENT_STATUS,
                                            {msg::SCHEMA_VERSION, {msg::ROLE_AGENT}},
                                            [&](const msg::AgentStatus& s, const auto&) {
                                              std::lock_guard<std::mutex> lock(m);
                                              got.push_back(s);
                                            });
  ASSERT_TRUE(WaitUntil([&] {
    std::lock_guard<std::mutex> lock(m);
    return !got.empty();
  }));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(got[0].robot_id().to_string(), "r1");
  EXPECT_EQ(got[0].header().schema_version(), msg::SCHEMA_VERSION);
  EXPECT_EQ(got[0].header().role(), msg::ROLE_AGENT);
  EXPECT_EQ(got[0].header().sender().to_string(), "r1");
  EXPECT_EQ(got[0].header().seq(), 1u);
  EXPECT_GT(got[0].header().stamp_ns(), 0u);
}

// A participant made with start_enabled false stays off the network, its readers made
// meanwhile hearing nothing, until Enable() starts them all together (a reader made while
// samples flow can crash Fast DDS 2.9, see Participant::Options).
TEST_F(DdsTest, AParticipantMadeDisabledIsOffTheNetworkUntilEnabled) {
  Participant w(Options("writer"));
  Writer<msg::AgentStatusPubSubType> writer(w, topic::AGENT_STATUS, Agent("r1"));
  msg::AgentStatus status;
  status.robot_id("r1");
  ASSERT_TRUE(writer.Write(status));

  Participant::Options late = Options("late");
  late.start_enabled = false;
  Participant r(late);
  std::atomic<int> got{0};
  Reader<msg::AgentStatusPubSubType> reader(r, topic::AGENT_STATUS,
                                            {msg::SCHEMA_VERSION, {msg::ROLE_AGENT}},
                                            [&](const msg::AgentStatus&, const auto&) { ++got; });
  std::this_thread::sleep_for(1500ms);
  EXPECT_EQ(got.load(), 0);
  EXPECT_TRUE(w.Peers().empty());

  r.Enable();
  r.Enable();  // once is enough
  EXPECT_TRUE(WaitUntil([&] { return got.load() == 1; }));
  EXPECT_TRUE(WaitUntil([&] { return w.Peers().size() == 1; }));
}

// Each work cell's round is an instance of the announcement topic: an agent that joins
// late hears each cell's newest round, none it could only bid for in vain.
TEST_F(DdsTest, ALateAgentHearsOnlyEachCellsNewestRound) {
  Participant w(Options("allocator"));
  Writer<msg::TargetAnnouncementPubSubType> writer(
      w, topic::ALLOC_ANNOUNCE, {msg::SCHEMA_VERSION, msg::ROLE_ALLOCATOR, "allocator", 9});
  const auto announce = [&](std::uint64_t round, const std::string& cell) {
    msg::TargetAnnouncement a;
    a.round_id(round);
    a.cell_id(cell);
    a.target_ids().push_back("t" + std::to_string(round));
    ASSERT_TRUE(writer.Write(a));
  };
  announce(1, "cell1");
  announce(2, "cell2");
  announce(3, "cell1");
  announce(4, "cell1");

  Participant r(Options("agent"));
  std::mutex m;
  std::map<std::string, std::vector<std::uint64_t>> heard;
  Reader<msg::TargetAnnouncementPubSubType> reader(
      r, topic::ALLOC_ANNOUNCE, {msg::SCHEMA_VERSION, {msg::ROLE_ALLOCATOR}},
      [&](const msg::TargetAnnouncement& a, const auto&) {
        std::lock_guard<std::mutex> lock(m);
        heard[a.cell_id().to_string()].push_back(a.round_id());
      });
  ASSERT_TRUE(WaitUntil([&] {
    std::lock_guard<std::mutex> lock(m);
    return heard.size() == 2;
  }));
  std::this_thread::sleep_for(300ms);  // anything older would have come with them
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(heard,
            (std::map<std::string, std::vector<std::uint64_t>>{{"cell1", {4}}, {"cell2", {2}}}));
}

TEST_F(DdsTest, ReaderRejectsOtherSchemasRolesAndInvalidSamples) {
  Participant p(Options("p"));
  std::atomic<int> accepted{0};
  Reader<msg::AgentStatusPubSubType> reader(
      p, topic::AGENT_STATUS, {msg::SCHEMA_VERSION, {msg::ROLE_AGENT}},
      [&](const msg::AgentStatus&, const auto&) { ++accepted; }, {},
      [](const msg::AgentStatus& s) {
        return s.robot_id().size() == 0 ? Fails("empty robot id") : Check(Ok{});
      });
  Writer<msg::AgentStatusPubSubType> old_build(p, topic::AGENT_STATUS, Agent("r1", 99));
  Writer<msg::AgentStatusPubSubType> impostor(p, topic::AGENT_STATUS,
                                              {msg::SCHEMA_VERSION, msg::ROLE_WORLD, "world", 1});
  Writer<msg::AgentStatusPubSubType> good(p, topic::AGENT_STATUS, Agent("r2"));
  ASSERT_TRUE(WaitUntil([&] { return reader.matched() == 3; }));
  msg::AgentStatus s;
  s.robot_id("r1");
  old_build.Write(s);
  s.robot_id("r3");
  impostor.Write(s);
  s.robot_id("");
  good.Write(s);
  s.robot_id("r2");
  good.Write(s);
  ASSERT_TRUE(WaitUntil([&] { return reader.accepted() + reader.rejected() == 4; }));
  EXPECT_EQ(reader.rejected(), 3u);
  EXPECT_EQ(accepted.load(), 1);
}

// A writer publishes in its sender's partition; a sample whose header names someone else
// is refused by every reader, from another participant as from the same one. (Under
// DDS-Security the permissions bind the partition to a certificate: tests/system.)
TEST_F(DdsTest, ASampleInAnotherSendersNameIsRejected) {
  Participant w(Options("writer"));
  Participant r(Options("reader"));
  std::mutex m;
  std::vector<std::string> got;
  auto on_sample = [&](const msg::AgentStatus& s, const auto&) {
    std::lock_guard<std::mutex> lock(m);
    got.push_back(s.robot_id().to_string());
  };
  Reader<msg::AgentStatusPubSubType> remote(r, topic::AGENT_STATUS,
                                            {msg::SCHEMA_VERSION, {msg::ROLE_AGENT}}, on_sample);
  Reader<msg::AgentStatusPubSubType> local(w, topic::AGENT_STATUS,
                                           {msg::SCHEMA_VERSION, {msg::ROLE_AGENT}}, on_sample);
  Writer<msg::AgentStatusPubSubType> r1(w, topic::AGENT_STATUS, Agent("r1"));
  ASSERT_TRUE(WaitUntil([&] { return remote.matched() == 1 && local.matched() == 1; }));
  msg::AgentStatus forged;
  forged.robot_id("r2");
  forged.header().schema_version(msg::SCHEMA_VERSION);
  forged.header().role(msg::ROLE_AGENT);
  forged.header().sender("r2");
  ASSERT_TRUE(r1.get()->write(&forged));  // past Writer::Write, which would stamp "r1"
  msg::AgentStatus own;
  own.robot_id("r1");
  ASSERT_TRUE(r1.Write(own));
  ASSERT_TRUE(WaitUntil([&] { return remote.accepted() + remote.rejected() == 2; }));
  ASSERT_TRUE(WaitUntil([&] { return local.accepted() + local.rejected() == 2; }));
  EXPECT_EQ(remote.rejected(), 1u);
  EXPECT_EQ(local.rejected(), 1u);
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(got, (std::vector<std::string>{"r1", "r1"}));
}

// A reader of some senders never matches the others' writers, and those never wait for
// its acknowledgements (work cells: an agent reads the motion claims of its own cell only).
TEST_F(DdsTest, AReaderOfSomeSendersMatchesOnlyTheirWriters) {
  Participant a(Options("cell1-agent"));
  Participant b(Options("cell2-agent"));
  Participant p(Options("reader"));
  std::mutex m;
  std::vector<std::string> got;
  Reader<msg::AgentStatusPubSubType> reader(p, topic::AGENT_STATUS,
                                            {msg::SCHEMA_VERSION, {msg::ROLE_AGENT}},
                                            [&](const msg::AgentStatus& s, const auto&) {
                                              std::lock_guard<std::mutex> lock(m);
                                              got.push_back(s.robot_id().to_string());
                                            },
                                            {}, {}, {"r1", "r2"});
  Reader<msg::AgentStatusPubSubType> every(p, topic::AGENT_STATUS, {msg::SCHEMA_VERSION, {}},
                                           [](const auto&, const auto&) {});
  Writer<msg::AgentStatusPubSubType> r1(a, topic::AGENT_STATUS, Agent("r1"));
  Writer<msg::AgentStatusPubSubType> r3(b, topic::AGENT_STATUS, Agent("r3"));
  // Both writers are discovered and matched by the reader of every sender; r1's by the
  // reader of its cell too, r3's not (and it never will be).
  ASSERT_TRUE(
      WaitUntil([&] { return every.matched() == 2 && r1.matched() == 2 && r3.matched() == 1; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(reader.matched(), 1);
  EXPECT_EQ(r3.matched(), 1);
  msg::AgentStatus s1, s3;
  s1.robot_id("r1");
  s3.robot_id("r3");
  ASSERT_TRUE(r3.Write(s3));
  ASSERT_TRUE(r1.Write(s1));
  ASSERT_TRUE(WaitUntil([&] { return reader.accepted() == 1 && every.accepted() == 2; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(got, std::vector<std::string>{"r1"});
}

// A writer in a scope of its sender ("world/cell1") is its sender's: every reader accepts
// it, and a reader of the scope gets nothing of the sender's other scopes. A sender's
// scope is not another sender's: "r1" cannot write in "world/...".
TEST_F(DdsTest, AScopedWritersSamplesAreItsSendersAndReachReadersOfTheScope) {
  Participant w(Options("world"));
  Participant p(Options("agent"));
  const Identity world{msg::SCHEMA_VERSION, msg::ROLE_WORLD, "world", 5};
  std::mutex m;
  std::vector<std::string> all, cell1, cell3;
  const auto record = [&](std::vector<std::string>& into) {
    return [&](const msg::AgentStatus& s, const auto&) {
      std::lock_guard<std::mutex> lock(m);
      into.push_back(s.robot_id().to_string());
    };
  };
  Reader<msg::AgentStatusPubSubType> every(p, topic::AGENT_STATUS, {msg::SCHEMA_VERSION, {}},
                                           record(all));
  Reader<msg::AgentStatusPubSubType> of_cell1(p, topic::AGENT_STATUS, {msg::SCHEMA_VERSION, {}},
                                              record(cell1), {}, {}, {"world/cell1"});
  Reader<msg::AgentStatusPubSubType> of_cell3(p, topic::AGENT_STATUS, {msg::SCHEMA_VERSION, {}},
                                              record(cell3), {}, {}, {"world/cell3"});
  Writer<msg::AgentStatusPubSubType> one(w, topic::AGENT_STATUS, world, "cell1");
  Writer<msg::AgentStatusPubSubType> two(w, topic::AGENT_STATUS, world, "cell2");
  // A writer of two scopes (cells simulated together) reaches readers of either, as its
  // sender's.
  Writer<msg::AgentStatusPubSubType> both(w, topic::AGENT_STATUS, world,
                                          std::vector<std::string>{"cell1", "cell3"});
  ASSERT_TRUE(
      WaitUntil([&] { return one.matched() == 2 && two.matched() == 1 && both.matched() == 3; }));
  msg::AgentStatus s1, s2, s5;
  s1.robot_id("r1");
  s2.robot_id("r3");
  s5.robot_id("r5");
  ASSERT_TRUE(one.Write(s1));
  ASSERT_TRUE(two.Write(s2));
  ASSERT_TRUE(both.Write(s5));
  ASSERT_TRUE(WaitUntil([&] {
    return every.accepted() == 3 && of_cell1.accepted() == 2 && of_cell3.accepted() == 1;
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  {
    std::lock_guard<std::mutex> lock(m);
    // Three writers: their samples come in any order.
    std::sort(all.begin(), all.end());
    std::sort(cell1.begin(), cell1.end());
    EXPECT_EQ(all, (std::vector<std::string>{"r1", "r3", "r5"}));
    EXPECT_EQ(cell1, (std::vector<std::string>{"r1", "r5"}));
    EXPECT_EQ(cell3, std::vector<std::string>{"r5"});
  }
  EXPECT_EQ(two.matched(), 1);
  EXPECT_TRUE(detail::CheckSender(p, "world", one.get()->get_instance_handle()));
  EXPECT_FALSE(detail::CheckSender(p, "r1", one.get()->get_instance_handle()));
  EXPECT_FALSE(detail::CheckSender(p, "worl", one.get()->get_instance_handle()));
  EXPECT_TRUE(detail::CheckSender(p, "world", both.get()->get_instance_handle()));
  EXPECT_FALSE(detail::CheckSender(p, "r5", both.get()->get_instance_handle()));
  EXPECT_THROW(Writer<msg::AgentStatusPubSubType>(w, topic::AGENT_STATUS, world, "cell*"),
               std::logic_error);
}

// Readers of one scope made and deleted while their writers write as fast as they can,
// and writers come and go (an agent creates its cell's readers once it knows its cell, mid
// discovery). Every reader gets samples, the writers that leave end their instances, and
// nothing hangs.
TEST_F(DdsTest, ScopedReadersComeAndGoWhileWritersFloodAndLeave) {
  Participant w(Options("world"));
  Participant p(Options("agent"));
  const Identity world{msg::SCHEMA_VERSION, msg::ROLE_WORLD, "world", 5};
  std::vector<std::unique_ptr<Writer<msg::AgentStatusPubSubType>>> writers;
  for (int k = 1; k <= 4; ++k) {
    writers.push_back(std::make_unique<Writer<msg::AgentStatusPubSubType>>(
        w, topic::AGENT_STATUS, world, fmt::format("cell{}", k)));
  }
  std::atomic<bool> stop{false};
  std::thread flood([&] {
    msg::AgentStatus s;
    while (!stop) {
      for (std::size_t k = 0; k < writers.size(); ++k) {
        s.robot_id(fmt::format("r{}", k + 1));
        writers[k]->Write(s);
      }
    }
  });
  Participant churn_p(Options("churn"));
  std::thread churn([&] {
    for (int i = 0; !stop; ++i) {
      Writer<msg::AgentStatusPubSubType> c(churn_p, topic::AGENT_STATUS, world,
                                           fmt::format("cell{}", 1 + i % 2));
      msg::AgentStatus s;
      s.robot_id("c");
      c.Write(s);
      std::this_thread::sleep_for(std::chrono::milliseconds(3));
    }
  });
  // A reader of cell1 that stays: the churning writers of cell1 come and go under it.
  std::atomic<int> gone{0};
  Reader<msg::AgentStatusPubSubType> steady(
      p, topic::AGENT_STATUS, {msg::SCHEMA_VERSION, {}}, [](const auto&, const auto&) {},
      [&](const msg::AgentStatus& last, bool) { gone += last.robot_id() == "c"; }, {},
      {"world/cell1"});
  int fed = 0;
  for (int i = 0; i < 20; ++i) {
    Reader<msg::AgentStatusPubSubType> reader(p, topic::AGENT_STATUS, {msg::SCHEMA_VERSION, {}},
                                              [](const auto&, const auto&) {}, {}, {},
                                              {fmt::format("world/cell{}", 1 + i % 2)});
    fed += WaitUntil([&] { return reader.accepted() > 5; });
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(WaitUntil([&] { return gone.load() > 0; }))
      << "the writers that leave end their instances";
  stop = true;
  flood.join();
  churn.join();
  EXPECT_EQ(fed, 20);
}

// Only the writer of an instance's last sample can end it: r2's agent disposing r1's key
// (after writing it, which readers refuse) ends nothing; r1's own disposal does.
// (mrtmp's roles never dispose; they end instances by leaving.)
TEST_F(DdsTest, OnlyTheInstancesWriterCanDisposeIt) {
  Participant r(Options("reader"));
  std::mutex m;
  std::vector<std::string> gone;
  Reader<msg::AgentStatusPubSubType> reader(
      r, topic::AGENT_STATUS, {msg::SCHEMA_VERSION, {msg::ROLE_AGENT}},
      [](const auto&, const auto&) {},
      [&](const msg::AgentStatus& last, bool disposed) {
        std::lock_guard<std::mutex> lock(m);
        gone.push_back(last.robot_id().to_string() + (disposed ? " disposed" : " lost"));
      },
      [](const msg::AgentStatus& s) {
        return s.robot_id() == s.header().sender() ? Check(Ok{}) : Fails("not its own");
      });
  Participant w(Options("writers"));
  Writer<msg::AgentStatusPubSubType> r1(w, topic::AGENT_STATUS, Agent("r1"));
  Writer<msg::AgentStatusPubSubType> r2(w, topic::AGENT_STATUS, Agent("r2"));
  ASSERT_TRUE(WaitUntil([&] { return reader.matched() == 2; }));
  msg::AgentStatus s;
  s.robot_id("r1");
  ASSERT_TRUE(r1.Write(s));
  ASSERT_TRUE(WaitUntil([&] { return reader.accepted() == 1; }));
  ASSERT_TRUE(r2.Write(s));  // r1's key from r2: refused
  ASSERT_TRUE(WaitUntil([&] { return reader.rejected() == 1; }));
  ASSERT_TRUE(r2.Dispose(s));
  ASSERT_TRUE(WaitUntil([&] { return reader.rejected() == 2; }));
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_TRUE(gone.empty());
  }
  // r1 goes on (its write brings the instance back in DDS), then ends it itself.
  ASSERT_TRUE(r1.Write(s));
  ASSERT_TRUE(WaitUntil([&] { return reader.accepted() == 2; }));
  ASSERT_TRUE(r1.Dispose(s));
  ASSERT_TRUE(WaitUntil([&] {
    std::lock_guard<std::mutex> lock(m);
    return !gone.empty();
  }));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(gone, std::vector<std::string>{"r1 disposed"});
}

TEST_F(DdsTest, LostWriterEndsItsInstances) {
  Participant r(Options("reader"));
  std::atomic<int> gone{0};
  std::string gone_id;
  std::mutex m;
  Reader<msg::AgentStatusPubSubType> reader(
      r, topic::AGENT_STATUS, {msg::SCHEMA_VERSION, {}}, [](const auto&, const auto&) {},
      [&](const msg::AgentStatus& last, bool) {
        std::lock_guard<std::mutex> lock(m);
        gone_id = last.robot_id().to_string();
        ++gone;
      });
  {
    Participant w(Options("writer"));
    Writer<msg::AgentStatusPubSubType> writer(w, topic::AGENT_STATUS, Agent("r9"));
    msg::AgentStatus s;
    s.robot_id("r9");
    writer.Write(s);
    ASSERT_TRUE(WaitUntil([&] { return reader.accepted() == 1; }));
  }  // the writer's participant leaves cleanly
  ASSERT_TRUE(WaitUntil([&] { return gone.load() == 1; }));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(gone_id, "r9");
}

}  // namespace
}  // namespace mrtmp::dds
