#include "mrtmp/task/and_or_graph.h"

#include <gtest/gtest.h>

#include "mrtmp/common/error.h"
#include "mrtmp/common/paths.h"

namespace mrtmp::task {
namespace {

const std::map<std::string, int> kActions = {{"pick", 1}, {"place", 1}, {"home", 0}};

Domain Clutter() { return Domain::Load(DataDir() / "domains" / "clutter.yaml", kActions); }

// A small assembly: the product needs both parts (AND), each of which can be made in two
// ways (OR).
const char* kAssembly = R"(
domain: assembly
entry: start
nodes:
  - start
  - part_a
  - part_b
  - {name: product, kind: success}
hyperarcs:
  - {name: make_a_fast, from: [start], to: part_a, cost: 1, actions: [pick a]}
  - {name: make_a_slow, from: [start], to: part_a, cost: 4, actions: [pick a]}
  - {name: make_b, from: [part_a], to: part_b, cost: 2, actions: [pick b]}
  - {name: join, from: [part_a, part_b], to: product, cost: 1, actions: [home]}
)";

Network::Choice Take(Network& n, const std::string& expected) {
  const auto c = n.Next();
  EXPECT_TRUE(c.has_value());
  if (!c) return {};
  EXPECT_EQ(n.arc(*c).name, expected);
  return *c;
}

TEST(AndOrGraphTest, TheClutterDomainLoadsWithItsNodesAndArcs) {
  const Domain d = Clutter();
  EXPECT_EQ(d.name, "clutter");
  EXPECT_EQ(d.entry, "start");
  ASSERT_NE(d.FindNode("target_picked"), nullptr);
  EXPECT_EQ(d.FindNode("target_picked")->kind, NodeSpec::Kind::kSuccess);
  EXPECT_EQ(d.FindNode("deepen")->kind, NodeSpec::Kind::kTransition);
  EXPECT_EQ(d.arcs.size(), 4u);
}

TEST(AndOrGraphTest, ForEachArcsAreOneAlternativePerBoundValueWithRankedCosts) {
  const Domain d = Clutter();
  const AugmentedGraph g(d, {{"target", {"t1"}}, {"blocker", {"o3", "o1"}}});
  std::vector<std::string> names;
  for (const auto& a : g.arcs()) names.push_back(a.name);
  EXPECT_EQ(names,
            (std::vector<std::string>{"enter", "grasp_target", "deliver_target",
                                      "remove_blocker[o3]", "remove_blocker[o1]", "next_graph"}));
  EXPECT_EQ(g.arcs()[1].actions[0].name, "pick");
  EXPECT_EQ(g.arcs()[1].actions[0].args, std::vector<std::string>{"t1"});
  EXPECT_EQ(g.arcs()[4].actions[1].args, std::vector<std::string>{"o1"});
  EXPECT_NEAR(g.arcs()[4].cost - g.arcs()[3].cost, 0.01, 1e-12);
  // Node 0 is the virtual node, solved from the start.
  EXPECT_EQ(g.nodes()[0].name, "virtual");
  EXPECT_TRUE(g.nodes()[0].solved);
}

// Best first: the target's grasp is cheapest; once it is found infeasible the first
// blocker, and removing it deepens the network.
TEST(AndOrGraphTest, TheSearchTriesTheTargetThenBlockersAndDeepens) {
  Network n(Clutter());
  n.Augment({{"target", {"t1"}}, {"blocker", {"o3", "o1"}}}, "start");
  EXPECT_EQ(n.depth(), 1);
  n.MarkSolved(Take(n, "enter"));
  const auto grasp = Take(n, "grasp_target");
  n.MarkInfeasible(grasp, "blocked");
  const auto remove = Take(n, "remove_blocker[o3]");
  n.MarkSolved(remove);
  // The OR choice is committed: the other alternatives from `start` are closed.
  EXPECT_EQ(n.graphs()[0].arcs()[4].state, Arc::State::kInfeasible);
  n.MarkSolved(Take(n, "next_graph"));
  EXPECT_TRUE(n.wants_augment());
  EXPECT_FALSE(n.succeeded());
  n.Augment({{"target", {"t1"}}, {"blocker", {}}}, "re-arranged o3");
  EXPECT_EQ(n.depth(), 2);
  EXPECT_FALSE(n.wants_augment());
  n.MarkSolved(Take(n, "enter"));
  const auto g2 = Take(n, "grasp_target");
  EXPECT_EQ(g2.graph, 1);
  n.MarkSolved(g2);
  n.MarkSolved(Take(n, "deliver_target"));
  EXPECT_TRUE(n.succeeded());
  EXPECT_FALSE(n.Next().has_value());
  ASSERT_EQ(n.transitions().size(), 2u);
  EXPECT_EQ(n.transitions()[1].from_graph, 0);
  EXPECT_EQ(n.transitions()[1].reason, "re-arranged o3");
}

TEST(AndOrGraphTest, AnArcNeedsAllItsChildrenAndTheCheaperAlternativeComesFirst) {
  Network n(Domain::Parse(kAssembly, "assembly.yaml", kActions));
  n.Augment({{"a", {}}}, "start");
  n.MarkSolved(Take(n, "enter"));
  const auto fast = Take(n, "make_a_fast");
  EXPECT_DOUBLE_EQ(fast.cost, 2);  // 1 + join 1: the chain to the head
  n.MarkInfeasible(fast, "no");
  n.MarkSolved(Take(n, "make_a_slow"));
  // join needs part_b as well: make_b comes first.
  n.MarkSolved(Take(n, "make_b"));
  n.MarkSolved(Take(n, "join"));
  EXPECT_TRUE(n.succeeded());
}

TEST(AndOrGraphTest, NothingFeasibleLeavesNoChoice) {
  Network n(Clutter());
  n.Augment({{"target", {"t1"}}, {"blocker", {}}}, "start");
  n.MarkSolved(Take(n, "enter"));
  n.MarkInfeasible(Take(n, "grasp_target"), "out of reach");
  EXPECT_FALSE(n.Next().has_value());
  EXPECT_FALSE(n.succeeded());
}

TEST(AndOrGraphTest, OlderGraphsGoStaleAndTheSearchStillWalksThem) {
  Network n(Clutter());
  n.Augment({{"target", {"t1"}}, {"blocker", {"o1"}}}, "start");
  n.Augment({{"target", {"t1"}}, {"blocker", {"o1"}}}, "again");
  for (const auto& a : n.graphs()[0].arcs()) {
    if (a.name != "enter") {
      EXPECT_EQ(a.state, Arc::State::kStale) << a.name;
    }
  }
  const auto before = n.arcs_examined();
  n.Next();
  EXPECT_EQ(n.arcs_examined() - before, n.graphs()[0].arcs().size() * 2);
}

void ExpectError(const std::string& text, const std::string& field, const std::string& what) {
  try {
    Domain::Parse(text, "bad.yaml", kActions);
    ADD_FAILURE() << "accepted: " << text;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.source(), "bad.yaml");
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(AndOrGraphTest, BadDomainsAreRefusedNamingFieldAndValue) {
  const std::string head = "domain: d\nentry: s\nnodes: [s, {name: g, kind: success}]\n";
  ExpectError(head + "hyperarcs:\n  - {name: a, from: [s], to: nowhere}\n", "to", "no such node");
  ExpectError(head + "hyperarcs:\n  - {name: a, from: [s], to: g, actions: [fly s]}\n",
              "actions[0]", "unknown action 'fly'");
  ExpectError(head + "hyperarcs:\n  - {name: a, from: [s], to: g, actions: [pick]}\n", "actions[0]",
              "takes 1 argument");
  ExpectError(head + "hyperarcs:\n  - {name: a, from: [s], to: g, cost: -1}\n", "cost", "negative");
  ExpectError(head + "hyperarcs:\n  - {name: a, from: [g], to: s}\n", "hyperarcs",
              "no sequence of hyper-arcs");
  ExpectError(head + "hyperarcs:\n  - {name: a, from: [s], to: g, colour: red}\n", "colour", "");
  ExpectError("domain: d\nentry: s\nnodes: [s]\nhyperarcs: []\n", "nodes", "success");
  ExpectError("domain: d\nentry: x\nnodes: [s, {name: g, kind: success}]\nhyperarcs: []\n", "entry",
              "no such node");
}

TEST(AndOrGraphTest, DocsShowTheClutterDomainVerbatim) {
  const std::string doc = ReadFile(DataDir().parent_path() / "docs" / "task_planning.md");
  const std::string domain = ReadFile(DataDir() / "domains" / "clutter.yaml");
  EXPECT_NE(doc.find("```yaml\n" + domain + "```"), std::string::npos)
      << "docs/task_planning.md must show deploy/domains/clutter.yaml verbatim";
}

}  // namespace
}  // namespace mrtmp::task
