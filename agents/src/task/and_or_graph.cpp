#include "mrtmp/task/and_or_graph.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mrtmp/common/error.h"
#include "mrtmp/common/yaml_field.h"

namespace mrtmp::task {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

NodeSpec::Kind KindFromText(const YamlField& f) {
  const std::string k = f.AsString();
  if (k == "state") return NodeSpec::Kind::kState;
  if (k == "success") return NodeSpec::Kind::kSuccess;
  if (k == "failure") return NodeSpec::Kind::kFailure;
  if (k == "transition") return NodeSpec::Kind::kTransition;
  f.Fail("must be state, success, failure or transition");
}

// "pick $blocker" -> {"pick", {"$blocker"}}.
Action ParseAction(const YamlField& f) {
  std::istringstream in(f.AsString());
  Action a;
  in >> a.name;
  for (std::string arg; in >> arg;) a.args.push_back(arg);
  if (a.name.empty()) f.Fail("an action needs a name");
  return a;
}

// Least cost from every node to the success node over the arcs, children -> parent.
std::vector<double> CostToGo(const std::vector<AugmentedGraph::Node>& nodes,
                             const std::vector<Arc>& arcs, double transition_cost) {
  std::vector<double> h(nodes.size(), kInf);
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    if (nodes[n].kind == NodeSpec::Kind::kSuccess) h[n] = 0;
    if (nodes[n].kind == NodeSpec::Kind::kTransition) h[n] = transition_cost;
  }
  // Bellman-Ford: costs are non-negative and the graph is small.
  for (std::size_t round = 0; round < nodes.size(); ++round) {
    bool changed = false;
    for (const Arc& a : arcs) {
      if (h[a.parent] == kInf) continue;
      for (int c : a.children) {
        if (a.cost + h[a.parent] < h[c]) {
          h[c] = a.cost + h[a.parent];
          changed = true;
        }
      }
    }
    if (!changed) break;
  }
  return h;
}

}  // namespace

const char* ArcStateName(Arc::State state) {
  switch (state) {
    case Arc::State::kOpen:
      return "open";
    case Arc::State::kSolved:
      return "solved";
    case Arc::State::kInfeasible:
      return "infeasible";
    case Arc::State::kStale:
      return "stale";
  }
  return "unknown";
}

const NodeSpec* Domain::FindNode(const std::string& name) const {
  for (const auto& n : nodes) {
    if (n.name == name) return &n;
  }
  return nullptr;
}

Domain Domain::Parse(const std::string& yaml_text, const std::string& source,
                     const std::map<std::string, int>& known_actions) {
  const YamlField root = YamlField::Parse(yaml_text, source);
  root.RejectUnknownKeys({"domain", "nodes", "entry", "hyperarcs"});
  Domain d;
  d.source = source;
  d.name = root["domain"].AsString();
  std::set<std::string> names;
  for (const auto& n : root["nodes"].Elements()) {
    NodeSpec spec;
    if (n.IsMap()) {
      n.RejectUnknownKeys({"name", "kind"});
      spec.name = n["name"].AsString();
      if (n.Has("kind")) spec.kind = KindFromText(n["kind"]);
    } else {
      spec.name = n.AsString();
    }
    if (spec.name.empty() || spec.name == "virtual")
      n.Fail("a node needs a name other than 'virtual'");
    if (!names.insert(spec.name).second) n.Fail("duplicate node name");
    d.nodes.push_back(spec);
  }
  const YamlField entry = root["entry"];
  d.entry = entry.AsString();
  if (!names.count(d.entry)) entry.Fail("no such node");
  std::set<std::string> arc_names;
  for (const auto& a : root["hyperarcs"].Elements()) {
    a.RejectUnknownKeys({"name", "from", "to", "cost", "for_each", "rank_cost", "actions"});
    ArcSpec spec;
    spec.name = a["name"].AsString();
    if (!arc_names.insert(spec.name).second) a["name"].Fail("duplicate hyper-arc name");
    spec.children = a["from"].AsStrings();
    if (spec.children.empty()) a["from"].Fail("a hyper-arc needs at least one child");
    for (std::size_t k = 0; k < spec.children.size(); ++k) {
      if (!names.count(spec.children[k])) a["from"][k].Fail("no such node");
    }
    spec.parent = a["to"].AsString();
    if (!names.count(spec.parent)) a["to"].Fail("no such node");
    if (a.Has("cost")) {
      spec.cost = a["cost"].AsDouble();
      if (spec.cost < 0) a["cost"].Fail("costs must not be negative");
    }
    if (a.Has("for_each")) spec.for_each = a["for_each"].AsString();
    if (a.Has("rank_cost")) {
      spec.rank_cost = a["rank_cost"].AsDouble();
      if (spec.rank_cost < 0) a["rank_cost"].Fail("costs must not be negative");
    }
    if (a.Has("actions")) {
      const YamlField actions = a["actions"];
      for (std::size_t k = 0; k < actions.size(); ++k) {
        Action act = ParseAction(actions[k]);
        if (!known_actions.empty()) {
          auto it = known_actions.find(act.name);
          if (it == known_actions.end()) {
            std::vector<std::string> known;
            for (const auto& [n, c] : known_actions) known.push_back(n);
            actions[k].Fail(
                fmt::format("unknown action '{}' (known: {})", act.name, fmt::join(known, ", ")));
          }
          if (static_cast<int>(act.args.size()) != it->second) {
            actions[k].Fail(fmt::format("action '{}' takes {} argument(s)", act.name, it->second));
          }
        }
        for (const auto& arg : act.args) {
          if (arg == "$") actions[k].Fail("an empty binding name");
        }
        spec.actions.push_back(std::move(act));
      }
    }
    d.arcs.push_back(std::move(spec));
  }
  const auto success = std::count_if(d.nodes.begin(), d.nodes.end(), [](const NodeSpec& n) {
    return n.kind == NodeSpec::Kind::kSuccess;
  });
  if (success != 1) root["nodes"].Fail("a domain needs exactly one node of kind success");
  // The success node must be reachable from the entry (transitions count: a new graph
  // starts at the entry again).
  AugmentedGraph probe(d, {});
  if (probe.cost_to_go(0) == kInf) {
    root["hyperarcs"].Fail(fmt::format(
        "no sequence of hyper-arcs leads from the entry '{}' to the success node", d.entry));
  }
  return d;
}

Domain Domain::Load(const std::filesystem::path& path,
                    const std::map<std::string, int>& known_actions) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path.string(), "", "", "cannot read the task domain file");
  std::stringstream text;
  text << in.rdbuf();
  return Parse(text.str(), path.string(), known_actions);
}

AugmentedGraph::AugmentedGraph(const Domain& domain, const Bindings& bindings)
    : bindings_(bindings) {
  nodes_.push_back({"virtual", NodeSpec::Kind::kState, true});
  std::map<std::string, int> index;
  for (const auto& n : domain.nodes) {
    index[n.name] = static_cast<int>(nodes_.size());
    nodes_.push_back({n.name, n.kind, false});
  }
  Arc enter;
  enter.name = "enter";
  enter.parent = index.at(domain.entry);
  enter.children = {0};
  enter.cost = 0;
  arcs_.push_back(enter);
  const auto resolve = [&](const std::string& arg, const std::string& loop_var,
                           const std::string& value, const std::string& arc) {
    if (arg.empty() || arg[0] != '$') return arg;
    const std::string var = arg.substr(1);
    if (var == loop_var) return value;
    auto it = bindings.find(var);
    // Probing a domain (no bindings) leaves the names as they are.
    if (bindings.empty()) return arg;
    if (it == bindings.end() || it->second.size() != 1) {
      throw ConfigError(domain.source, "hyperarcs." + arc, arg,
                        "names a binding the task does not provide as a single value");
    }
    return it->second.front();
  };
  for (const auto& spec : domain.arcs) {
    std::vector<std::string> values = {""};
    if (!spec.for_each.empty()) {
      auto it = bindings.find(spec.for_each);
      values = it == bindings.end() ? std::vector<std::string>{} : it->second;
      if (bindings.empty()) values = {"$" + spec.for_each};  // a probe: one stand-in
    }
    for (std::size_t k = 0; k < values.size(); ++k) {
      Arc a;
      a.name = spec.for_each.empty() ? spec.name : fmt::format("{}[{}]", spec.name, values[k]);
      a.value = values[k];
      a.parent = index.at(spec.parent);
      for (const auto& c : spec.children) a.children.push_back(index.at(c));
      a.cost = spec.cost + static_cast<double>(k) * spec.rank_cost;
      for (const auto& act : spec.actions) {
        Action r{act.name, {}};
        for (const auto& arg : act.args)
          r.args.push_back(resolve(arg, spec.for_each, values[k], spec.name));
        a.actions.push_back(std::move(r));
      }
      arcs_.push_back(std::move(a));
    }
  }
  // A transition costs what a fresh graph costs from its entry.
  const auto h0 = CostToGo(nodes_, arcs_, kInf);
  cost_to_go_ = CostToGo(nodes_, arcs_, h0[index.at(domain.entry)]);
}

bool AugmentedGraph::Enabled(const Arc& arc) const {
  return std::all_of(arc.children.begin(), arc.children.end(),
                     [&](int c) { return nodes_[c].solved; });
}

void AugmentedGraph::Solve(int arc) {
  Arc& a = arcs_[arc];
  a.state = Arc::State::kSolved;
  nodes_[a.parent].solved = true;
  for (std::size_t k = 0; k < arcs_.size(); ++k) {
    Arc& o = arcs_[k];
    if (static_cast<int>(k) == arc || o.state != Arc::State::kOpen) continue;
    std::vector<int> x = o.children, y = a.children;
    std::sort(x.begin(), x.end());
    std::sort(y.begin(), y.end());
    if (x == y) {
      o.state = Arc::State::kInfeasible;
      o.note = "another hyper-arc from the same state was chosen: " + a.name;
    }
  }
}

int AugmentedGraph::FindNode(const std::string& name) const {
  for (std::size_t n = 0; n < nodes_.size(); ++n) {
    if (nodes_[n].name == name) return static_cast<int>(n);
  }
  return -1;
}

bool AugmentedGraph::succeeded() const {
  return std::any_of(nodes_.begin(), nodes_.end(),
                     [](const Node& n) { return n.solved && n.kind == NodeSpec::Kind::kSuccess; });
}

bool AugmentedGraph::failed() const {
  return std::any_of(nodes_.begin(), nodes_.end(),
                     [](const Node& n) { return n.solved && n.kind == NodeSpec::Kind::kFailure; });
}

bool AugmentedGraph::reached_transition() const {
  return std::any_of(nodes_.begin(), nodes_.end(), [](const Node& n) {
    return n.solved && n.kind == NodeSpec::Kind::kTransition;
  });
}

AugmentedGraph& Network::Augment(const Bindings& bindings, const std::string& reason) {
  if (!graphs_.empty()) {
    for (Arc& a : graphs_.back().arcs()) {
      if (a.state == Arc::State::kOpen) a.state = Arc::State::kStale;
    }
  }
  transitions_.push_back(
      {static_cast<int>(graphs_.size()) - 1, static_cast<int>(graphs_.size()), reason});
  graphs_.emplace_back(domain_, bindings);
  return graphs_.back();
}

std::optional<Network::Choice> Network::Next() {
  std::optional<Choice> best;
  // Every graph of the network is searched: superseded graphs hold only stale arcs, but
  // the search does not know that without looking (the paper's O(n d)).
  for (int g = static_cast<int>(graphs_.size()) - 1; g >= 0; --g) {
    const AugmentedGraph& graph = graphs_[g];
    for (std::size_t k = 0; k < graph.arcs().size(); ++k) {
      ++arcs_examined_;
      const Arc& a = graph.arcs()[k];
      if (a.state != Arc::State::kOpen || !graph.Enabled(a)) continue;
      const double cost = a.cost + graph.cost_to_go(a.parent);
      if (cost == kInf) continue;
      if (!best || cost < best->cost) best = Choice{g, static_cast<int>(k), cost};
    }
  }
  return best;
}

void Network::MarkSolved(const Choice& c) { graphs_[c.graph].Solve(c.arc); }

void Network::MarkInfeasible(const Choice& c, const std::string& why) {
  Arc& a = graphs_[c.graph].arcs()[c.arc];
  a.state = Arc::State::kInfeasible;
  a.note = why;
}

bool Network::succeeded() const {
  return std::any_of(graphs_.begin(), graphs_.end(),
                     [](const AugmentedGraph& g) { return g.succeeded(); });
}

bool Network::wants_augment() const {
  return !graphs_.empty() && graphs_.back().reached_transition();
}

}  // namespace mrtmp::task
