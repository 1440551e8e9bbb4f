#include "mrtmp/allocator/allocation.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include "mrtmp/common/scene_generator.h"

namespace mrtmp::allocator {
namespace {

// Bids written as {robot, target, {obstacles...}}; robots and targets in order of first use.
struct B {
  std::string robot, target;
  std::set<std::string> obstacles;
  bool feasible = true;
};

AllocationProblem Problem(const std::vector<B>& bids) {
  AllocationProblem p;
  for (const auto& b : bids) {
    if (std::find(p.robots.begin(), p.robots.end(), b.robot) == p.robots.end())
      p.robots.push_back(b.robot);
    if (std::find(p.targets.begin(), p.targets.end(), b.target) == p.targets.end())
      p.targets.push_back(b.target);
    p.bids[{b.robot, b.target}] = {b.feasible, b.obstacles};
  }
  return p;
}

Assignments Solve(const AllocationProblem& p, AllocationOptions o = {}) {
  auto r = Allocate(p, o);
  EXPECT_TRUE(std::holds_alternative<Assignments>(r)) << std::get<AllocationError>(r).message;
  return std::get<Assignments>(r);
}

// A seed whose random order of the targets is `order` (the greedy order is seeded).
AllocationOptions InOrder(const AllocationProblem& p, const std::vector<std::string>& order,
                          AllocationMode mode = AllocationMode::kGreedy) {
  for (std::uint64_t seed = 1; seed < 10000; ++seed) {
    AllocationOptions o;
    o.seed = seed;
    o.mode = mode;
    if (Solve(p, o).target_order == order) return o;
  }
  ADD_FAILURE() << "no seed gives that order";
  return {};
}

const Assignment& Of(const Assignments& a, const std::string& target) {
  for (const auto& s : a.assignments) {
    if (s.target == target) return s;
  }
  throw std::runtime_error("target not assigned: " + target);
}

TEST(AllocationTest, EachTargetGoesToTheRobotWithFewestObstacles) {
  const auto p = Problem(
      {{"r1", "t1", {"a"}}, {"r2", "t1", {"b", "c"}}, {"r1", "t2", {"d", "e"}}, {"r2", "t2", {}}});
  const auto a = Solve(p);
  EXPECT_EQ(Of(a, "t1").robot, "r1");
  EXPECT_EQ(Of(a, "t2").robot, "r2");
  EXPECT_DOUBLE_EQ(Of(a, "t1").utility, 0.5);
  EXPECT_DOUBLE_EQ(Of(a, "t2").utility, 1.0);
  EXPECT_DOUBLE_EQ(a.combined_utility, 1.5);
  EXPECT_EQ(a.makespan, 1);
  EXPECT_TRUE(a.unallocatable.empty());
}

// Intra-robot double counting: objects r1 clears for t1 are not counted again for t2.
TEST(AllocationTest, IntraRobotObjectsAreCountedOnce) {
  const auto p = Problem({{"r1", "t1", {"a", "b"}},
                          {"r2", "t1", {"a", "b", "c"}},
                          {"r1", "t2", {"a", "b", "c"}},
                          {"r2", "t2", {"x", "y"}}});
  const auto a = Solve(p, InOrder(p, {"t1", "t2"}));
  EXPECT_EQ(Of(a, "t1").robot, "r1");
  // For t2: r1 has 3 - 2 = 1 left (c), r2 has 2: r1 again, second in its queue.
  EXPECT_EQ(Of(a, "t2").robot, "r1");
  EXPECT_EQ(Of(a, "t2").rearrangements, 1);
  EXPECT_EQ(Of(a, "t2").counted, std::vector<std::string>{"c"});
  EXPECT_EQ(Of(a, "t2").queue_position, 1);
  EXPECT_EQ(a.queues.at("r1"), (std::vector<std::string>{"t1", "t2"}));
}

// Inter-robot double counting, the set rule: what r1 clears for t1 counts for r2's t2,
// although both are first in their queues and run at the same time.
TEST(AllocationTest, SetRuleCountsOtherRobotsObjectsOnce) {
  const auto p = Problem({{"r1", "t1", {"a", "b"}},
                          {"r2", "t1", {"a", "b", "c", "d"}},
                          {"r1", "t2", {"e", "f", "g"}},
                          {"r2", "t2", {"a", "b", "h"}}});
  AllocationOptions o = InOrder(p, {"t1", "t2"});
  o.double_counting = DoubleCounting::kSet;
  const auto a = Solve(p, o);
  EXPECT_EQ(a.double_counting, DoubleCounting::kSet);
  EXPECT_EQ(Of(a, "t1").robot, "r1");
  EXPECT_EQ(Of(a, "t2").robot, "r2");
  EXPECT_EQ(Of(a, "t2").rearrangements, 1) << "a and b are r1's for t1";
  EXPECT_EQ(Of(a, "t2").counted, std::vector<std::string>{"h"});
}

// The paper's rule (sec. 3.2, the default): another robot's objects are discounted only
// for a task that starts after that robot's task is done. The example: t1 goes to
// r1 first; for t2, r1 (second in its queue) has {b, c} left, r2 (first in its queue, at
// the same time as t1) all of {a, b, d}: t2 goes to r1, 2 against 3. The set rule ties
// them (2 and 2) and gives t2 to r2, the idle one.
TEST(AllocationTest, PaperRuleDiscountsOnlyTasksDoneBeforeTheTaskStarts) {
  const auto p = Problem({{"r1", "t1", {"a"}},
                          {"r2", "t1", {"a", "e", "f"}},
                          {"r1", "t2", {"a", "b", "c"}},
                          {"r2", "t2", {"a", "b", "d"}}});
  const AllocationOptions o = InOrder(p, {"t1", "t2"});
  const auto paper = Solve(p, o);
  EXPECT_EQ(paper.double_counting, DoubleCounting::kPaper);
  EXPECT_EQ(Of(paper, "t1").robot, "r1");
  EXPECT_EQ(Of(paper, "t2").robot, "r1");
  EXPECT_EQ(Of(paper, "t2").queue_position, 1);
  EXPECT_EQ(Of(paper, "t2").counted, (std::vector<std::string>{"b", "c"}));
  AllocationOptions set = o;
  set.double_counting = DoubleCounting::kSet;
  const auto s = Solve(p, set);
  EXPECT_EQ(Of(s, "t2").robot, "r2");
  EXPECT_EQ(Of(s, "t2").counted, (std::vector<std::string>{"b", "d"}));
}

// Later rounds of queues: r2's second task starts after r1's first is done, so r1's
// objects count for it; r2's first task, at the same time as r1's, gets no discount.
TEST(AllocationTest, PaperRuleDiscountsOtherRobotsTasksAtEarlierQueuePositions) {
  const auto p = Problem({{"r1", "t1", {"a", "b"}},
                          {"r2", "t1", {"a", "b", "c", "d", "e"}},
                          {"r1", "t2", {"x", "y", "z", "w"}},
                          {"r2", "t2", {"a"}},
                          {"r1", "t3", {"p", "q", "s", "u"}},
                          {"r2", "t3", {"a", "b", "h"}}});
  const auto a = Solve(p, InOrder(p, {"t1", "t2", "t3"}));
  EXPECT_EQ(Of(a, "t1").robot, "r1");
  EXPECT_EQ(Of(a, "t2").robot, "r2");
  EXPECT_EQ(Of(a, "t2").queue_position, 0);
  EXPECT_EQ(Of(a, "t2").counted, std::vector<std::string>{"a"}) << "t1 runs at the same time";
  EXPECT_EQ(Of(a, "t3").robot, "r2");
  EXPECT_EQ(Of(a, "t3").queue_position, 1);
  // a: r2's own t2; b: r1's t1, at position 0 < 1.
  EXPECT_EQ(Of(a, "t3").counted, std::vector<std::string>{"h"});
}

// The set form and equation (1) differ when an object lies in several earlier sets.
TEST(AllocationTest, SetFormNeverCountsAnObjectTwiceWhereEquationOneGoesNegative) {
  const auto p = Problem({{"r1", "t1", {"a", "b"}}, {"r1", "t2", {"a", "c"}}, {"r1", "t3", {"a"}}});
  const auto a = Solve(p, InOrder(p, {"t1", "t2", "t3"}));
  EXPECT_EQ(Of(a, "t2").rearrangements, 1);
  EXPECT_EQ(Of(a, "t3").rearrangements, 0);
  EXPECT_EQ(PaperRearrangements(p, "r1", "t3", {{"r1", "t1"}, {"r1", "t2"}}), -1);
  // With disjoint earlier sets both forms agree.
  EXPECT_EQ(PaperRearrangements(p, "r1", "t2", {{"r1", "t1"}}), Of(a, "t2").rearrangements);
}

// Ties: to a tied robot without a task; when all or none have one, at random (seeded).
TEST(AllocationTest, TiesGoToAnIdleRobotElseAtRandom) {
  const auto p =
      Problem({{"r1", "t1", {"a"}}, {"r2", "t1", {"b"}}, {"r1", "t2", {"c"}}, {"r2", "t2", {"d"}}});
  std::set<std::string> first_winners;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    AllocationOptions o;
    o.seed = seed;
    const auto a = Solve(p, o);
    const auto& first = Of(a, a.target_order[0]);
    const auto& second = Of(a, a.target_order[1]);
    first_winners.insert(first.robot);
    EXPECT_NE(first.robot, second.robot) << "the second tie goes to the robot without a task";
    EXPECT_EQ(Solve(p, o).assignments.front().robot, first.robot)
        << "the same seed, the same answer";
  }
  EXPECT_EQ(first_winners.size(), 2u) << "both robots win the first tie for some seed";
  // All tied robots have tasks: at random between them.
  const auto q = Problem({{"r1", "t1", {"a"}},
                          {"r2", "t1", {"z", "y"}},
                          {"r1", "t2", {"z", "y"}},
                          {"r2", "t2", {"b"}},
                          {"r1", "t3", {"c"}},
                          {"r2", "t3", {"d"}}});
  std::set<std::string> third;
  for (std::uint64_t seed = 1; seed <= 200 && third.size() < 2; ++seed) {
    AllocationOptions o;
    o.seed = seed;
    const auto a = Solve(q, o);
    if (a.target_order.back() == "t3" && Of(a, "t1").robot == "r1" && Of(a, "t2").robot == "r2") {
      third.insert(Of(a, "t3").robot);
    }
  }
  EXPECT_EQ(third.size(), 2u);
}

TEST(AllocationTest, UnreachableTargetIsUnallocatable) {
  auto p = Problem({{"r1", "t1", {}},
                    {"r2", "t1", {}, false},
                    {"r1", "t2", {}, false},
                    {"r2", "t2", {}, false}});
  const auto a = Solve(p);
  EXPECT_EQ(a.unallocatable, std::vector<std::string>{"t2"});
  EXPECT_EQ(a.assignments.size(), 1u);
  // A robot that did not bid at all counts as unable.
  p.bids.erase({"r1", "t1"});
  EXPECT_EQ(Solve(p).unallocatable.size(), 2u);
}

TEST(AllocationTest, BadProblemsAreErrorsNamingTheCulprit) {
  using Kind = AllocationError::Kind;
  const auto error = [](const AllocationProblem& p) {
    return std::get<AllocationError>(Allocate(p));
  };
  AllocationProblem p = Problem({{"r1", "t1", {"a"}}});
  p.objects = {"b"};
  EXPECT_EQ(error(p).kind, Kind::kUnknownObject);
  EXPECT_NE(error(p).message.find("unknown object 'a'"), std::string::npos);
  p.objects.clear();
  p.bids[{"r9", "t1"}] = {};
  EXPECT_EQ(error(p).kind, Kind::kUnknownBid);
  p.bids.erase({"r9", "t1"});
  p.targets.push_back("t1");
  EXPECT_EQ(error(p).kind, Kind::kDuplicateId);
  EXPECT_EQ(error(AllocationProblem{}).kind, Kind::kNoRobots);
}

// Greedy is myopic: taking the cheapest robot for t1 costs more on t2.
TEST(AllocationTest, OptimalBeatsGreedyWhereGreedyIsMyopic) {
  const auto p = Problem({{"r1", "t1", {"a"}},
                          {"r2", "t1", {"b", "c"}},
                          {"r1", "t2", {"b", "c", "d"}},
                          {"r2", "t2", {"b", "c"}}});
  const auto g = Solve(p, InOrder(p, {"t1", "t2"}));
  EXPECT_EQ(Of(g, "t1").robot, "r1");
  EXPECT_NEAR(g.combined_utility, 0.5 + 1.0 / 3, 1e-12);
  const auto o = Solve(p, InOrder(p, {"t1", "t2"}, AllocationMode::kOptimal));
  EXPECT_TRUE(o.proven);
  EXPECT_EQ(Of(o, "t1").robot, "r2");
  EXPECT_EQ(Of(o, "t2").robot, "r2");
  EXPECT_NEAR(o.combined_utility, 1.0 / 3 + 1.0, 1e-12);
}

// Makespan: the most re-arrangements of any one robot, traded against utility.
TEST(AllocationTest, MakespanSpreadsTheWork) {
  const auto p = Problem({{"r1", "t1", {"a", "b"}},
                          {"r2", "t1", {"a", "b", "e"}},
                          {"r1", "t2", {"c", "d"}},
                          {"r2", "t2", {"c", "d", "f"}}});
  const auto o = Solve(p, {AllocationMode::kOptimal, 1});
  EXPECT_EQ(o.makespan, 4) << "both to r1";
  const auto m = Solve(p, {AllocationMode::kMakespan, 1});
  EXPECT_EQ(m.makespan, 3);
  EXPECT_NE(Of(m, "t1").robot, Of(m, "t2").robot);
  EXPECT_NEAR(m.combined_utility, 1.0 / 3 + 0.25, 1e-12);
}

// Every assignment of robots to the targets, in `order`, counted as the allocation does.
struct Brute {
  double best_utility = -1;
  int best_makespan = 1 << 30;
  double utility_at_best_makespan = -1;
};
Brute BruteForce(const AllocationProblem& p, const std::vector<std::string>& order,
                 DoubleCounting rule) {
  Brute b;
  const std::size_t R = p.robots.size(), T = order.size();
  std::vector<std::size_t> pick(T, 0);
  while (true) {
    // Per object, the (robot, queue position) of the tasks that re-arrange it.
    std::map<std::string, std::vector<std::pair<std::string, int>>> cleared;
    std::map<std::string, int> load, tasks;
    double u = 0;
    bool valid = true;
    for (std::size_t k = 0; k < T && valid; ++k) {
      // A target no robot can reach stays out; otherwise the picked robot must be able to.
      bool reachable = false;
      for (const auto& r : p.robots) reachable = reachable || p.bids.at({r, order[k]}).feasible;
      if (!reachable) continue;
      const Bid& bid = p.bids.at({p.robots[pick[k]], order[k]});
      if (!bid.feasible) {
        valid = false;
        break;
      }
      const std::string& robot = p.robots[pick[k]];
      const int position = tasks[robot]++;
      int n = 0;
      for (const auto& o : bid.obstacles) {
        bool before = false;
        for (const auto& [q, at] : cleared[o])
          before = before || rule == DoubleCounting::kSet || q == robot || at < position;
        n += !before;
      }
      for (const auto& o : bid.obstacles) cleared[o].push_back({robot, position});
      load[robot] += n;
      u += 1.0 / (1 + n);
    }
    if (valid) {
      int makespan = 0;
      for (const auto& [r, l] : load) makespan = std::max(makespan, l);
      b.best_utility = std::max(b.best_utility, u);
      if (makespan < b.best_makespan ||
          (makespan == b.best_makespan && u > b.utility_at_best_makespan)) {
        b.best_makespan = makespan;
        b.utility_at_best_makespan = u;
      }
    }
    std::size_t k = 0;
    while (k < T && ++pick[k] == R) pick[k++] = 0;
    if (k == T) break;
  }
  return b;
}

// On random problems the exact modes are never worse than greedy at their own aims, and
// a search cut short says so.
TEST(AllocationTest, ExactModesAreNeverWorseThanGreedy) {
  SeededRandom rng(4);
  int unproven = 0;
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<B> bids;
    for (int r = 0; r < 3; ++r) {
      for (int t = 0; t < 6; ++t) {
        B b{fmt::format("r{}", r), fmt::format("t{}", t), {}, rng.Uniform() > 0.1};
        for (int o = 0; o < 12; ++o) {
          if (rng.Uniform() < 0.25) b.obstacles.insert(fmt::format("o{}", o));
        }
        bids.push_back(b);
      }
    }
    const auto p = Problem(bids);
    for (const DoubleCounting rule : {DoubleCounting::kPaper, DoubleCounting::kSet}) {
      SCOPED_TRACE(DoubleCountingName(rule));
      const auto solve = [&](AllocationMode mode) {
        AllocationOptions options{mode, 9};
        options.double_counting = rule;
        return Solve(p, options);
      };
      const auto g = solve(AllocationMode::kGreedy);
      const auto o = solve(AllocationMode::kOptimal);
      const auto m = solve(AllocationMode::kMakespan);
      EXPECT_TRUE(o.proven && m.proven);
      // Against every one of the R^T assignments, in the same target order.
      const auto brute = BruteForce(p, o.target_order, rule);
      EXPECT_NEAR(o.combined_utility, brute.best_utility, 1e-12);
      EXPECT_EQ(m.makespan, brute.best_makespan);
      EXPECT_NEAR(m.combined_utility, brute.utility_at_best_makespan, 1e-12);
      EXPECT_GE(o.combined_utility, g.combined_utility - 1e-12);
      EXPECT_LE(m.makespan, g.makespan);
      EXPECT_EQ(o.unallocatable, g.unallocatable);
    }
    const auto g = Solve(p, {AllocationMode::kGreedy, 9});
    const auto o = Solve(p, {AllocationMode::kOptimal, 9});
    // A search cut short: never worse than greedy, and it says whether it finished.
    AllocationOptions cut{AllocationMode::kOptimal, 9, 10};
    const auto c = Solve(p, cut);
    unproven += !c.proven;
    EXPECT_EQ(c.proven, c.nodes <= 10);
    EXPECT_GE(c.combined_utility, g.combined_utility - 1e-12);
    EXPECT_LE(c.combined_utility, o.combined_utility + 1e-12);
  }
  EXPECT_GT(unproven, 0);
}

// --split-subtasks: a robot tied with the named one clears its share of the blockers.
TEST(AllocationTest, TiedRobotsShareTheBlockers) {
  const auto p = Problem({{"r1", "t1", {"a", "b", "c", "d"}}, {"r2", "t1", {"a", "b", "c", "e"}}});
  AllocationOptions o;
  o.split_subtasks = true;
  const auto a = Solve(p, o);
  const Assignment& s = Of(a, "t1");
  ASSERT_EQ(s.helpers.size(), 1u);
  const std::string helper = s.robot == "r1" ? "r2" : "r1";
  EXPECT_EQ(s.helpers[0].first, helper);
  // The helper takes every other shared object it can reach (a, b, c are in both sets).
  EXPECT_EQ(s.helpers[0].second, std::vector<std::string>{"b"});
  EXPECT_EQ(a.makespan, 3) << "the named robot keeps a, c and its own";
  // Without the option the named robot clears everything.
  EXPECT_TRUE(Of(Solve(p), "t1").helpers.empty());
  EXPECT_EQ(Solve(p).makespan, 4);
}

}  // namespace
}  // namespace mrtmp::allocator
