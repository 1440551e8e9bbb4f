// The walk that finds what an augmented graph offers to move (ClearingCandidates): what
// blocks the target, what blocks that, and so on to any depth.
#include <map>

#include <gtest/gtest.h>

#include "mrtmp/agents/tmp_loop.h"

namespace mrtmp::agents {
namespace {

using Relation = std::map<std::string, std::vector<std::string>>;

// blockers_of over a fixed relation, counting the calls per object.
struct Blockers {
  explicit Blockers(Relation r = {}) : relation(std::move(r)) {}
  Relation relation;
  std::map<std::string, int> calls;
  std::vector<std::string> operator()(const std::string& id) {
    ++calls[id];
    auto it = relation.find(id);
    return it == relation.end() ? std::vector<std::string>{} : it->second;
  }
};

ClearingWalk Walk(Blockers& b, int max_explored = 16, int max_candidates = 8,
                  std::set<std::string> refused = {}, std::set<std::string> seen = {}) {
  return ClearingCandidates(
      "t", [&](const std::string& id) { return b(id); },
      [&](const std::string& id) { return !refused.count(id); }, max_explored, max_candidates,
      std::move(seen));
}

using Names = std::vector<std::string>;

// Six levels: only the last object of the chain can be grasped. A walk cut at three
// levels (blockers, theirs, and theirs) would never offer it.
TEST(ClearingWalkTest, AChainOfBlockersIsFollowedToItsFreeEnd) {
  Blockers b({{"t", {"a"}}, {"a", {"b"}}, {"b", {"c"}}, {"c", {"d"}}, {"d", {"e"}}, {"e", {"f"}}});
  const ClearingWalk w = Walk(b);
  EXPECT_EQ(w.candidates, (Names{"f", "a", "b", "c", "d", "e"}));
  EXPECT_TRUE(w.exhausted);
  for (const auto& id : {"t", "a", "b", "c", "d", "e", "f"}) EXPECT_EQ(b.calls[id], 1) << id;
}

TEST(ClearingWalkTest, TheWalkIsBreadthFirstAndFreeObjectsComeFirst) {
  // a and b block t; a is free, b is blocked by c (free) and by a.
  Blockers b({{"t", {"a", "b"}}, {"b", {"c", "a"}}});
  const ClearingWalk w = Walk(b);
  EXPECT_EQ(w.candidates, (Names{"a", "c", "b"}));
  EXPECT_TRUE(w.exhausted);
}

TEST(ClearingWalkTest, CyclesAreLookedIntoOnceAndTheTargetIsNeverOffered) {
  Blockers b({{"t", {"a"}}, {"a", {"b", "t"}}, {"b", {"a", "t"}}});
  const ClearingWalk w = Walk(b);
  EXPECT_EQ(w.candidates, (Names{"a", "b"}));
  EXPECT_TRUE(w.exhausted);
  EXPECT_EQ(b.calls["t"], 1);
  EXPECT_EQ(b.calls["a"], 1);
  EXPECT_EQ(b.calls["b"], 1);
}

TEST(ClearingWalkTest, WhatMayNotBeMovedIsNeitherOfferedNorWalkedThrough) {
  // x is another robot's share: y, which blocks only x, is not this pick's business.
  Blockers b({{"t", {"x", "a"}}, {"x", {"y"}}});
  const ClearingWalk w = Walk(b, 16, 8, {"x"});
  EXPECT_EQ(w.candidates, (Names{"a"}));
  EXPECT_EQ(b.calls.count("x"), 0u);
  EXPECT_EQ(b.calls.count("y"), 0u);
}

TEST(ClearingWalkTest, WhatIsAlreadySeenIsNotOffered) {
  Blockers b({{"t", {"held", "a"}}});
  EXPECT_EQ(Walk(b, 16, 8, {}, {"held"}).candidates, (Names{"a"}));
}

TEST(ClearingWalkTest, TheLimitsCutTheWalkAndSaySo) {
  Blockers chain({{"t", {"a"}}, {"a", {"b"}}, {"b", {"c"}}, {"c", {"d"}}, {"d", {"e"}}});
  // Three looked into (t, a, b): c was found, not looked into; it comes before the
  // blocked ones.
  ClearingWalk w = Walk(chain, 3);
  EXPECT_EQ(w.candidates, (Names{"c", "a", "b"}));
  EXPECT_FALSE(w.exhausted);
  EXPECT_EQ(chain.calls.count("c"), 0u);
  // Everything looked into, but not all offered.
  Blockers wide({{"t", {"a", "b", "c", "d"}}});
  w = Walk(wide, 16, 3);
  EXPECT_EQ(w.candidates, (Names{"a", "b", "c"}));
  EXPECT_FALSE(w.exhausted);
  // A target nothing blocks offers nothing, and nothing more is to be found.
  Blockers none;
  w = Walk(none);
  EXPECT_TRUE(w.candidates.empty());
  EXPECT_TRUE(w.exhausted);
}

}  // namespace
}  // namespace mrtmp::agents
