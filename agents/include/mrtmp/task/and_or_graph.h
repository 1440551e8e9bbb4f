#pragma once

/// @file
/// AND/OR graphs for task planning (paper sec. 2.2 and 3.4; Karami et al., arXiv
/// 2104.01549): the domain they are instantiated from, the augmented graph with its
/// virtual node, and the network of augmented graphs that deepens at run time. Nothing
/// here knows about geometry, motion or DDS: the caller (the TMP interface) checks the
/// actions of a hyper-arc and reports back.
///
/// Direction: a hyper-arc maps its children (every one must hold: AND) to one parent,
/// the state reached once its actions are carried out. Several hyper-arcs into the same
/// parent are alternatives (OR). The domain's success node is the head.

#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mrtmp::task {

/// One action a hyper-arc stands for, e.g. {"pick", {"$blocker"}}. Arguments starting
/// with '$' are bindings, resolved when a graph is instantiated.
struct Action {
  std::string name;
  std::vector<std::string> args;
};

/// A state of the domain.
struct NodeSpec {
  enum class Kind {
    kState,
    kSuccess,     ///< the head: the task is done
    kFailure,     ///< terminal failure: the task cannot be done
    kTransition,  ///< reaching it deepens the network: a new augmented graph follows
  };
  std::string name;
  Kind kind = Kind::kState;
};

/// A hyper-arc of the domain: children (AND) -> parent.
struct ArcSpec {
  std::string name;
  std::vector<std::string> children;
  std::string parent;
  double cost = 1;
  /// Empty, or a list binding: the arc is instantiated once per bound value (in the
  /// binding's order), the k-th costing `cost + k * rank_cost`, with `$<for_each>` in
  /// its actions resolved to that value.
  std::string for_each;
  double rank_cost = 0;
  std::vector<Action> actions;
};

/// A task domain: its states and hyper-arcs, loaded from a file (docs/task_planning.md, "Task domains").
struct Domain {
  std::string name;
  std::string source;  ///< the file it came from
  std::vector<NodeSpec> nodes;
  std::string entry;  ///< the node the virtual node of every augmented graph leads to
  std::vector<ArcSpec> arcs;

  const NodeSpec* FindNode(const std::string& name) const;

  /// Parses domain YAML; `source` names it in errors. `known_actions` (if not empty)
  /// are the action names the caller can carry out, with their argument count. Throws
  /// ConfigError naming the field and value: unknown keys, nodes or actions, a domain
  /// without a success node or whose success node cannot be reached from the entry.
  static Domain Parse(const std::string& yaml_text, const std::string& source,
                      const std::map<std::string, int>& known_actions = {});
  static Domain Load(const std::filesystem::path& path,
                     const std::map<std::string, int>& known_actions = {});
};

/// Values of a graph's bindings: a scalar ("target": {"t1"}) or a list ("blocker": {...}).
using Bindings = std::map<std::string, std::vector<std::string>>;

/// An instantiated hyper-arc.
struct Arc {
  enum class State {
    kOpen,        ///< not tried yet
    kSolved,      ///< its actions were carried out
    kInfeasible,  ///< its actions were found infeasible or failed
    kStale,       ///< its graph was superseded by a newer one
  };
  std::string name;  ///< the domain arc's name, with "[value]" for a for_each arc
  int parent = -1;
  std::vector<int> children;
  double cost = 0;
  std::vector<Action> actions;  ///< bindings resolved
  std::string value;            ///< the for_each value, if any
  State state = State::kOpen;
  std::string note;  ///< why it is infeasible
};

const char* ArcStateName(Arc::State state);

/// One augmented graph: the domain instantiated with the workspace of one moment. Node
/// 0 is the virtual node, solved from the start, which joins the graph to the network;
/// arc 0 leads from it to the domain's entry.
class AugmentedGraph {
 public:
  /// Throws ConfigError when an action names a binding that `bindings` lacks.
  AugmentedGraph(const Domain& domain, const Bindings& bindings);

  struct Node {
    std::string name;
    NodeSpec::Kind kind = NodeSpec::Kind::kState;
    bool solved = false;
  };
  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<Arc>& arcs() const { return arcs_; }
  std::vector<Arc>& arcs() { return arcs_; }
  const Bindings& bindings() const { return bindings_; }

  /// Least cost from a node to the success node along a chain of arcs (infinite when it
  /// cannot get there; the other children of an AND arc are not counted); reaching a
  /// transition node costs what a fresh graph costs from its entry.
  double cost_to_go(int node) const { return cost_to_go_[node]; }
  /// True when every child of the arc is solved.
  bool Enabled(const Arc& arc) const;
  /// Marks the arc solved and its parent reached. Solving an arc commits the OR choice:
  /// the other open arcs from the same states (the same children) become infeasible.
  void Solve(int arc);
  bool succeeded() const;
  bool failed() const;
  /// A transition node is reached: the network must deepen.
  bool reached_transition() const;
  int FindNode(const std::string& name) const;

 private:
  std::vector<Node> nodes_;
  std::vector<Arc> arcs_;
  std::vector<double> cost_to_go_;
  Bindings bindings_;
};

/// The network of augmented graphs (paper sec. 3.4): one graph per moment the workspace
/// changed (a re-arrangement carried out, or a motion that failed), each joined to the
/// previous one by a transition into its virtual node. The depth d is the number of graphs.
class Network {
 public:
  explicit Network(Domain domain) : domain_(std::move(domain)) {}

  /// A new augmented graph for the workspace described by `bindings`, joined to the
  /// newest one (whose open arcs become stale). `reason` says why (kept for the report).
  AugmentedGraph& Augment(const Bindings& bindings, const std::string& reason);

  /// A hyper-arc to carry out next: graph index, arc index and its cost to the head.
  struct Choice {
    int graph = -1;
    int arc = -1;
    double cost = 0;  ///< arc cost plus the parent's cost to go
  };
  /// Best first: the cheapest open, enabled arc over the whole network (ties: the
  /// newest graph, then domain order). Nothing when no arc is open and enabled.
  std::optional<Choice> Next();
  const Arc& arc(const Choice& c) const { return graphs_[c.graph].arcs()[c.arc]; }

  void MarkSolved(const Choice& c);
  void MarkInfeasible(const Choice& c, const std::string& why);

  bool succeeded() const;
  /// The newest graph reached a transition node.
  bool wants_augment() const;
  int depth() const { return static_cast<int>(graphs_.size()); }
  const std::vector<AugmentedGraph>& graphs() const { return graphs_; }
  const Domain& domain() const { return domain_; }

  struct Transition {
    int from_graph = -1;  ///< -1: the first graph
    int to_graph = 0;
    std::string reason;
  };
  const std::vector<Transition>& transitions() const { return transitions_; }
  /// Arcs examined by Next so far (the search's unit of cost, for benchmarks).
  std::uint64_t arcs_examined() const { return arcs_examined_; }

 private:
  Domain domain_;
  std::vector<AugmentedGraph> graphs_;
  std::vector<Transition> transitions_;
  std::uint64_t arcs_examined_ = 0;
};

}  // namespace mrtmp::task
