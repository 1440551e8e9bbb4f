// The world process over DDS: a late joiner gets the whole state at once; commands from
// an agent are executed or rejected with the reason; malformed and foreign commands do
// not hurt it.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "mrtmp/common/dds.h"
#include "mrtmp/common/domain_lock.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/scene_generator.h"
#include "mrtmp/msg/execution.h"
#include "mrtmp/msg/executionPubSubTypes.h"
#include "mrtmp/msg/topics.h"
#include "mrtmp/msg/world.h"
#include "mrtmp/msg/worldPubSubTypes.h"
#include "test_support.h"
#include "world_peer.h"

namespace mrtmp::test {
namespace {

using namespace std::chrono_literals;

class WorldProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = std::make_unique<DomainLock>(DomainLock::Acquire());
    bg_.Start("world", Bin("mrtmp-world"),
              {"--domain", std::to_string(domain_->id()), "--stay", "--time-scale", "0", "--report",
               dir_ + "/world.json", "--scene", Source("deploy/scenes/two_pandas_example.yaml")});
  }
  void TearDown() override { bg_.supervisor().StopAll(std::chrono::seconds(10)); }
  std::string dir_ = FreshDir();
  std::unique_ptr<DomainLock> domain_;
  Background bg_;
};

TEST_F(WorldProcessTest, LateJoinerGetsTheWholeStateAtOnce) {
  ASSERT_TRUE(
      bg_.WaitFor([&] { return bg_.output().find("serving scene") != std::string::npos; }, 20s))
      << bg_.output();
  std::this_thread::sleep_for(1s);  // the objects have settled and gone to sleep
  Peer late(domain_->id(), "late", msg::ROLE_TOOL);
  late.ReadWorld();
  ASSERT_TRUE(late.Wait([&] { return late.object.size() == 6 && late.robot.size() == 2; }, 10s))
      << late.object.size() << " objects, " << late.robot.size() << " robots\n"
      << bg_.output();
  for (const auto& [id, o] : late.object) {
    EXPECT_EQ(o.status(), msg::OBJECT_ON_TABLE) << id;
    EXPECT_NEAR(o.pose().position().z(), 0.81, 1e-3) << id;
  }
  EXPECT_EQ(late.robot["r1"].positions().size(), 8u);
  EXPECT_EQ(late.robot["r1"].activity(), msg::ROBOT_IDLE);
}

TEST_F(WorldProcessTest, ExecutesValidCommandsAndRejectsTheRest) {
  Peer agent(domain_->id(), "r1");
  agent.ReadWorld();
  dds::Writer<msg::TrajectoryCommandPubSubType> writer(*agent.participant, topic::EXEC_COMMAND,
                                                       agent.identity);
  ASSERT_TRUE(agent.Wait([&] { return agent.robot.count("r1") > 0; }, 20s)) << bg_.output();
  const std::uint64_t version_before = agent.robot["r1"].world_version();
  ASSERT_TRUE(agent.Wait([&] { return writer.matched() > 0; }, 10s));

  // A malformed command: a NaN and one joint short. The world answers and stays up.
  msg::TrajectoryCommand bad = TurnJoint1(1, 0.3);
  bad.waypoints()[4].positions()[2] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(writer.Write(bad));
  msg::TrajectoryCommand short_one = TurnJoint1(2, 0.3);
  short_one.waypoints()[3].positions().pop_back();
  ASSERT_TRUE(writer.Write(short_one));
  ASSERT_TRUE(agent.Wait([&] { return agent.result.count(1) && agent.result.count(2); }, 10s))
      << bg_.output();
  EXPECT_EQ(agent.result[1].status(), msg::EXEC_REJECTED);
  EXPECT_NE(agent.result[1].reason().to_string().find("not finite"), std::string::npos)
      << agent.result[1].reason().to_string();
  EXPECT_EQ(agent.result[2].status(), msg::EXEC_REJECTED);
  EXPECT_NE(agent.result[2].reason().to_string().find("6 positions for 7 joints"),
            std::string::npos)
      << agent.result[2].reason().to_string();

  // A command for r1 from someone who is not r1 is refused at the door: no result.
  Peer other(domain_->id(), "r2");
  dds::Writer<msg::TrajectoryCommandPubSubType> foreign(*other.participant, topic::EXEC_COMMAND,
                                                        other.identity);
  ASSERT_TRUE(agent.Wait([&] { return foreign.matched() > 0; }, 10s));
  msg::TrajectoryCommand impostor = TurnJoint1(3, 0.3);
  ASSERT_TRUE(foreign.Write(impostor));

  // A valid one runs; the arm ends where it was sent.
  msg::TrajectoryCommand good = TurnJoint1(4, 0.3);
  ASSERT_TRUE(writer.Write(good));
  ASSERT_TRUE(agent.Wait([&] { return agent.result.count(4) > 0; }, 20s)) << bg_.output();
  EXPECT_EQ(agent.result[4].status(), msg::EXEC_DONE) << agent.result[4].reason().to_string();
  EXPECT_NEAR(agent.result[4].execution_time(), 1.0, 0.02);
  EXPECT_TRUE(agent.result[4].contacts().empty());
  EXPECT_EQ(agent.result.count(3), 0u);
  // While it ran, its state went out at 30 Hz of simulated time.
  {
    std::lock_guard<std::mutex> lock(agent.mutex);
    // The median spacing: a sample the reader's KEEP_LAST history replaced before it was
    // taken would only widen one gap.
    const auto& t = agent.executing_samples["r1"];
    ASSERT_GE(t.size(), 10u);
    std::vector<double> gaps;
    for (std::size_t i = 1; i < t.size(); ++i) gaps.push_back(t[i] - t[i - 1]);
    std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
    EXPECT_NEAR(gaps[gaps.size() / 2], 1.0 / 30, 1e-3) << t.size() << " samples";
  }
  ASSERT_TRUE(
      agent.Wait([&] { return std::abs(agent.robot["r1"].positions()[0] - 0.3) < 1e-6; }, 5s));
  EXPECT_EQ(agent.robot["r1"].activity(), msg::ROBOT_IDLE);
  // The move made new world versions; the result names the one the arm ended at.
  EXPECT_GT(agent.robot["r1"].world_version(), version_before);
  EXPECT_GE(agent.result[4].world_version(), agent.robot["r1"].world_version());

  // The same request again is a duplicate.
  good.request_id(4);
  ASSERT_TRUE(writer.Write(good));
  std::this_thread::sleep_for(500ms);
  bg_.supervisor().StopAll(std::chrono::seconds(10));
  const auto report = ReadJson(dir_ + "/world.json");
  EXPECT_EQ(report["execution"]["results"]["done"], 1);
  EXPECT_EQ(report["execution"]["results"]["rejected"], 3) << report["execution"].dump();
  EXPECT_EQ(report["received"]["samples"][topic::EXEC_COMMAND]["rejected"], 1)
      << report["received"]["samples"].dump();
}

// Shoulder forward and elbow opened: the hand goes down into the table. The world says so
// in the result and on the collision topic.
TEST_F(WorldProcessTest, ACollisionIsPublishedOnTheContactTopic) {
  Peer agent(domain_->id(), "r1");
  agent.ReadWorld();
  dds::Writer<msg::TrajectoryCommandPubSubType> writer(*agent.participant, topic::EXEC_COMMAND,
                                                       agent.identity);
  ASSERT_TRUE(agent.Wait([&] { return agent.robot.count("r1") > 0 && writer.matched() > 0; }, 20s))
      << bg_.output();
  msg::TrajectoryCommand down =
      MoveFromHome(1, {0, 1.2 + 0.785398, 0, -1.0 + 2.356194, 0, 0, 0}, 3.0);
  ASSERT_TRUE(writer.Write(down));
  ASSERT_TRUE(agent.Wait([&] { return agent.result.count(1) > 0; }, 20s)) << bg_.output();
  ASSERT_TRUE(agent.Wait([&] { return !agent.collision.empty(); }, 5s))
      << agent.result[1].status() << " " << agent.result[1].reason().to_string() << "\n"
      << bg_.output();
  std::lock_guard<std::mutex> lock(agent.mutex);
  ASSERT_FALSE(agent.result[1].contacts().empty()) << agent.result[1].reason().to_string();
  bool table = false;
  for (const auto& e : agent.collision) {
    EXPECT_EQ(e.robot_id().to_string(), "r1");
    EXPECT_EQ(e.request_id(), 1u);
    table = table || e.contact().body_b().to_string() == "table";
  }
  EXPECT_TRUE(table);
}

// A world serving R Pandas around one table (the generator's), read by an observer of
// every partition and by robot r1's scope ("world/reach/r1"), with r1's `meets` from the
// scene; robots turn their shoulders when told, each commanded by its own agent.
class ScopedWorld {
 public:
  explicit ScopedWorld(int robots) : domain_(DomainLock::Acquire()) {
    ClutterOptions g;
    g.robots = robots;
    g.objects = std::max(8, 2 * robots);
    g.seed = 31;
    std::ofstream(dir_ + "/scene.yaml") << SceneToYaml(GenerateClutterScene(g));
    bg.Start("world", Bin("mrtmp-world"),
             {"--domain", std::to_string(domain_.id()), "--stay", "--time-scale", "1", "--report",
              dir_ + "/world.json", "--scene", dir_ + "/scene.yaml"});
    all = std::make_unique<Peer>(domain_.id(), "all", msg::ROLE_TOOL);
    all->ReadWorld();
    r1 = std::make_unique<Peer>(domain_.id(), "r1");
    r1->ReadWorld({"world/reach/r1"});
    scene_ = std::make_unique<dds::Reader<msg::SceneInfoPubSubType>>(
        *r1->participant, topic::WORLD_SCENE,
        dds::ReaderChecks{msg::SCHEMA_VERSION, {msg::ROLE_WORLD}},
        [this](const msg::SceneInfo& m, const auto&) {
          std::lock_guard<std::mutex> lock(mutex_);
          for (const auto& r : m.robots()) {
            if (r.robot_id().to_string() != "r1") continue;
            meets_.clear();
            for (const auto& id : r.meets()) meets_.push_back(id.to_string());
          }
        });
  }
  ~ScopedWorld() { bg.supervisor().StopAll(std::chrono::seconds(10)); }

  // Every arm heard by the observer, and by r1's scope those r1's `meets` lists.
  bool Ready(std::size_t robots) {
    return all->Wait([&] { return all->robot.size() == robots; }, 30s) &&
           r1->Wait(
               [&] {
                 std::lock_guard<std::mutex> lock(mutex_);
                 return !meets_.empty() && r1->robot.size() == meets_.size();
               },
               10s);
  }
  std::vector<std::string> meets() {
    std::lock_guard<std::mutex> lock(mutex_);
    return meets_;
  }
  // Each of `ids` turns its shoulder 0.3 rad in 1 s; returns once the observer heard each
  // one's motion end.
  bool Turn(const std::vector<std::string>& ids) {
    std::vector<std::unique_ptr<Peer>> agents;
    std::vector<std::unique_ptr<dds::Writer<msg::TrajectoryCommandPubSubType>>> writers;
    for (const std::string& id : ids) {
      agents.push_back(std::make_unique<Peer>(domain_.id(), id));
      writers.push_back(std::make_unique<dds::Writer<msg::TrajectoryCommandPubSubType>>(
          *agents.back()->participant, topic::EXEC_COMMAND, agents.back()->identity));
    }
    for (auto& w : writers) {
      if (!all->Wait([&] { return w->matched() > 0; }, 10s)) return false;
    }
    for (std::size_t k = 0; k < writers.size(); ++k) {
      msg::TrajectoryCommand c = TurnJoint1(k + 1, 0.3);
      c.robot_id(ids[k]);
      if (!writers[k]->Write(c)) return false;
    }
    return all->Wait(
        [&] {
          for (const auto& id : ids) {
            const auto it = all->robot.find(id);
            if (all->executing_samples[id].size() < 10 || it == all->robot.end() ||
                it->second.activity() != msg::ROBOT_IDLE)
              return false;
          }
          return true;
        },
        30s);
  }
  // Samples of moving arms a peer heard, per simulated second of motion.
  static double MovingSamplesPerSecond(Peer& p) {
    std::lock_guard<std::mutex> lock(p.mutex);
    std::size_t n = 0;
    for (const auto& [id, t] : p.executing_samples) n += t.size();
    return n / 1.0;  // every motion lasts 1 s of simulated time
  }

  Background bg;
  std::unique_ptr<Peer> all, r1;

 private:
  std::string dir_ = FreshDir();
  DomainLock domain_;
  std::mutex mutex_;
  std::vector<std::string> meets_;
  std::unique_ptr<dds::Reader<msg::SceneInfoPubSubType>> scene_;
};

// Around one table of 16 Pandas the world writes each arm's states only where the agents
// of the arms that can meet it read (the scope "reach/<robot>" of each, as the scene's
// RobotSpec.meets lists them): an agent reading its own scope hears a moving arm it can
// meet at 30 Hz and nothing of one it cannot, while a reader of every partition hears
// both.
TEST(WorldScopesTest, AroundOneTableAnArmsStatesReachOnlyTheAgentsWhoseArmsCanMeetIt) {
  ScopedWorld w(16);
  ASSERT_TRUE(w.Ready(16)) << w.bg.output();
  const std::vector<std::string> meets = w.meets();
  EXPECT_LT(meets.size(), 16u);
  {
    std::lock_guard<std::mutex> lock(w.r1->mutex);
    for (const auto& [id, state] : w.r1->robot)
      EXPECT_TRUE(std::find(meets.begin(), meets.end(), id) != meets.end()) << id;
  }
  std::string far;
  for (int k = 16; k > 1 && far.empty(); --k) {
    const std::string id = "r" + std::to_string(k);
    if (std::find(meets.begin(), meets.end(), id) == meets.end()) far = id;
  }
  const std::string near = meets.back() == "r1" ? meets.front() : meets.back();
  ASSERT_FALSE(far.empty());
  ASSERT_NE(near, "r1");
  ASSERT_TRUE(w.Turn({near, far})) << w.bg.output();
  ASSERT_TRUE(w.r1->Wait([&] { return w.r1->executing_samples[near].size() >= 10; }, 10s));
  std::this_thread::sleep_for(500ms);
  std::lock_guard<std::mutex> lock(w.r1->mutex);
  EXPECT_EQ(w.r1->executing_samples.count(far), 0u) << far << " cannot meet r1";
}

// What an agent hears of the arms stays near flat as the table grows: with every arm
// moving, r1's scope hears the arms that can meet r1 (all 4 of 4; 7 to 9 of 16), 30 samples
// per simulated second each, while a reader of every partition hears all R. Counts of
// samples per simulated second of motion, not timings.
TEST(WorldScopesTest, WithEveryArmMovingAnAgentHearsOnlyThoseThatCanMeetItsOwn) {
  std::map<int, std::pair<double, double>> heard;  // R -> (r1's scope, every partition)
  std::map<int, std::size_t> meets;
  for (int robots : {4, 16}) {
    ScopedWorld w(robots);
    ASSERT_TRUE(w.Ready(robots)) << w.bg.output();
    meets[robots] = w.meets().size();
    std::vector<std::string> ids;
    for (int k = 1; k <= robots; ++k) ids.push_back("r" + std::to_string(k));
    ASSERT_TRUE(w.Turn(ids)) << w.bg.output();
    std::this_thread::sleep_for(300ms);
    heard[robots] = {ScopedWorld::MovingSamplesPerSecond(*w.r1),
                     ScopedWorld::MovingSamplesPerSecond(*w.all)};
  }
  EXPECT_EQ(meets[4], 4u);
  EXPECT_LE(meets[16], 16u * 2 / 3);
  for (const auto& [robots, counts] : heard) {
    // 30 Hz of each arm heard (29 of a 1 s motion, one run: 116 and 116 at R = 4, 203 and
    // 464 at R = 16); a sample the KEEP_LAST history replaced before it was taken, under
    // load, is one fewer.
    EXPECT_LE(counts.second, 31.0 * robots) << "R = " << robots;
    EXPECT_GE(counts.second, 20.0 * robots) << "R = " << robots;
    EXPECT_LE(counts.first, 31.0 * meets[robots]) << "R = " << robots;
    EXPECT_GE(counts.first, 20.0 * meets[robots]) << "R = " << robots;
  }
  EXPECT_LT(heard[16].first, 0.7 * heard[16].second) << "r1 hears most arms at R = 16";
}

}  // namespace
}  // namespace mrtmp::test
