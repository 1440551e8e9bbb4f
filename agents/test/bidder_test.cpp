// Bidding (paper sec. 3.1-3.2) as the agent's coordination loop runs it: one bid per
// target in order, ended by a stop or a newer round, a sign of life while it lasts, and
// infeasible bids, saying why, without the robot's model.
#include "mrtmp/agents/bidder.h"

#include <functional>

#include <gtest/gtest.h>

#include "motion/panda.h"
#include "mrtmp/common/scene_generator.h"

namespace mrtmp::agents {
namespace {

constexpr std::uint64_t kRoundAllocator = 11;

Scene BidderClutter() {
  ClutterOptions o;
  o.objects = 6;
  o.num_targets = 3;
  o.seed = 5;
  return GenerateClutterScene(o);  // robots r1, r2
}

// r1's coordinator with the world of `scene` known, the Panda's description with it or
// not, and an allocator heard.
AgentCoordinator KnowingTheWorld(const Scene& scene, bool with_description) {
  AgentCoordinator c("r1", 42, {});
  c.Tick(0);
  SceneNews news;
  news.statics = scene;
  for (const auto& o : scene.objects) news.object_ids.push_back(o.id);
  news.objects_expected = scene.objects.size();
  news.digest = SceneDigest(scene);
  if (with_description) news.description = motion::test::PandaModel()->description();
  c.OnScene(news, 0.1);
  for (const auto& o : scene.objects) c.OnObject({o, ObjectStatus::kOnTable, "", 1});
  for (const auto& r : scene.robots) c.OnArm(r.id, {{"j"}, {0.1}, 0.08, "", 1}, 0);
  c.OnWorldStatus(1, 0, 1);
  c.OnRunStatus(false, false, "");
  c.Tick(0.2);
  return c;
}

// Records what the bidder sends; its clock moves `tick` s at every reading.
struct RecordingPort : Bidder::Port {
  std::vector<ObstacleBid> bids;
  int alive = 0;
  bool stop = false;
  double tick = 0;
  mutable double now = 0;
  std::function<void(const ObstacleBid&)> on_bid;

  bool PublishBid(const ObstacleBid& bid) override {
    bids.push_back(bid);
    if (on_bid) on_bid(bid);
    return true;
  }
  void Alive() override { ++alive; }
  bool StopRequested() const override { return stop; }
  double Clock() const override { return now += tick; }
};

struct BidderFixture {
  Scene scene = BidderClutter();
  std::mutex mutex;
  AgentCoordinator coord;
  RecordingPort port;
  Bidder bidder;
  explicit BidderFixture(bool with_description = true)
      : coord(KnowingTheWorld(scene, with_description)), bidder("r1", 42, {}, mutex, coord, port) {}
};

TEST(BidderTest, EveryTargetGetsABidInOrderAndTheReportKeepsThem) {
  BidderFixture f;
  ASSERT_EQ(f.scene.targets.size(), 3u);
  f.bidder.Round(1, f.scene.targets);
  ASSERT_EQ(f.port.bids.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(f.port.bids[i].target, f.scene.targets[i]);
    EXPECT_EQ(f.port.bids[i].round, 1u);
    EXPECT_EQ(f.port.bids[i].robot, "r1");
    EXPECT_EQ(f.port.bids[i].agent_epoch, 42u);
  }
  // The generator puts every target within some robot's reach: r1 reaches some of them.
  int feasible = 0;
  for (const auto& b : f.port.bids) feasible += b.feasible;
  EXPECT_GT(feasible, 0);
  EXPECT_EQ(f.coord.Report().at("received").at("bids").size(), 3u);
  EXPECT_NE(f.coord.activity(), AgentActivity::kBidding);  // bidding ended
}

TEST(BidderTest, ANewerRoundEndsTheBidding) {
  BidderFixture f;
  f.coord.OnAnnouncement(kRoundAllocator, 1, f.scene.targets, {"r1", "r2"});
  f.port.on_bid = [&](const ObstacleBid&) {
    std::lock_guard<std::mutex> lock(f.mutex);
    f.coord.OnAnnouncement(kRoundAllocator, 2, f.scene.targets, {"r1", "r2"});
  };
  f.bidder.Round(1, f.scene.targets);
  EXPECT_EQ(f.port.bids.size(), 1u);
  EXPECT_EQ(f.coord.Report().at("received").at("bids").size(), 1u);
}

TEST(BidderTest, AStopEndsTheBidding) {
  BidderFixture f;
  f.port.on_bid = [&](const ObstacleBid&) { f.port.stop = true; };
  f.bidder.Round(1, f.scene.targets);
  EXPECT_EQ(f.port.bids.size(), 1u);
}

TEST(BidderTest, TheAgentShowsItIsAliveWhileBiddingLasts) {
  BidderFixture f;
  f.port.tick = 1.1;  // more than a second between two readings
  f.bidder.Round(1, f.scene.targets);
  EXPECT_EQ(f.port.bids.size(), 3u);
  EXPECT_EQ(f.port.alive, 3);
  BidderFixture quick;
  quick.bidder.Round(1, quick.scene.targets);
  EXPECT_EQ(quick.port.alive, 0);
}

TEST(BidderTest, WithoutTheRobotsModelEveryBidIsInfeasibleAndSaysWhy) {
  BidderFixture f(false);
  f.bidder.Round(1, f.scene.targets);
  ASSERT_EQ(f.port.bids.size(), 3u);
  for (const auto& b : f.port.bids) {
    EXPECT_FALSE(b.feasible);
    EXPECT_EQ(b.reason, "no robot model to select obstacles with");
  }
}

}  // namespace
}  // namespace mrtmp::agents
