#include "mrtmp/allocator/allocation.h"

#include <algorithm>
#include <optional>

#include <fmt/format.h>

#include "mrtmp/common/scene_generator.h"

namespace mrtmp::allocator {

const char* AllocationModeName(AllocationMode mode) {
  switch (mode) {
    case AllocationMode::kGreedy:
      return "greedy";
    case AllocationMode::kOptimal:
      return "optimal";
    case AllocationMode::kMakespan:
      return "makespan";
  }
  return "?";
}

const char* DoubleCountingName(DoubleCounting rule) {
  switch (rule) {
    case DoubleCounting::kPaper:
      return "paper";
    case DoubleCounting::kSet:
      return "set";
  }
  return "?";
}

namespace {

// The problem with robots and targets as indices; obstacle sets as sorted vectors of
// object indices.
struct Indexed {
  int R = 0, T = 0;
  std::vector<std::string> object_names;
  // feasible[t][r], sets[t][r]
  std::vector<std::vector<bool>> feasible;
  std::vector<std::vector<std::vector<int>>> sets;
};

Indexed Index(const AllocationProblem& p) {
  Indexed x;
  x.R = static_cast<int>(p.robots.size());
  x.T = static_cast<int>(p.targets.size());
  std::map<std::string, int> object_index;
  x.feasible.assign(x.T, std::vector<bool>(x.R, false));
  x.sets.assign(x.T, std::vector<std::vector<int>>(x.R));
  for (int t = 0; t < x.T; ++t) {
    for (int r = 0; r < x.R; ++r) {
      auto it = p.bids.find({p.robots[r], p.targets[t]});
      if (it == p.bids.end() || !it->second.feasible) continue;
      x.feasible[t][r] = true;
      for (const auto& o : it->second.obstacles) {
        auto [oi, added] = object_index.emplace(o, static_cast<int>(x.object_names.size()));
        if (added) x.object_names.push_back(o);
        x.sets[t][r].push_back(oi->second);
      }
      std::sort(x.sets[t][r].begin(), x.sets[t][r].end());
    }
  }
  return x;
}

// The tasks assigned so far and, for every object, the tasks (robot, queue position) whose
// obstacle sets hold it: what will have been re-arranged, and by when. Tasks are taken
// back last first (the search's backtracking).
class Ledger {
 public:
  Ledger(const Indexed& x, DoubleCounting rule)
      : x_(x), rule_(rule), by_object_(x.object_names.size()), tasks_(x.R, 0) {}

  // The objects of r's set for t that r's next task would still have to re-arrange.
  std::vector<int> Counted(int t, int r) const {
    std::vector<int> out;
    for (int o : x_.sets[t][r]) {
      if (!Discounted(o, r, tasks_[r])) out.push_back(o);
    }
    return out;
  }
  // True when some assigned task re-arranges o, whoever runs it and when.
  bool AnyHolds(int o) const { return !by_object_[o].empty(); }
  int tasks(int r) const { return tasks_[r]; }

  void Push(int t, int r) {
    for (int o : x_.sets[t][r]) by_object_[o].push_back({r, tasks_[r]});
    ++tasks_[r];
    history_.push_back({t, r});
  }
  void Pop() {
    const auto [t, r] = history_.back();
    history_.pop_back();
    --tasks_[r];
    for (int o : x_.sets[t][r]) by_object_[o].pop_back();
  }

 private:
  // Whether o is re-arranged before robot r's task at queue position p starts: by one of
  // r's earlier tasks, or (kPaper) by another robot's task at an earlier position.
  bool Discounted(int o, int r, int p) const {
    for (const auto& [q, position] : by_object_[o]) {
      if (rule_ == DoubleCounting::kSet || q == r || position < p) return true;
    }
    return false;
  }

  const Indexed& x_;
  DoubleCounting rule_;
  std::vector<std::vector<std::pair<int, int>>> by_object_;
  std::vector<int> tasks_;
  std::vector<std::pair<int, int>> history_;
};

double Utility(int rearrangements) { return 1.0 / (1.0 + rearrangements); }

// One complete choice: robot per target (in the target order), -1 when unallocatable.
struct Choice {
  std::vector<int> robot;
};

Assignments Describe(const AllocationProblem& p, const Indexed& x, const std::vector<int>& order,
                     const Choice& c, AllocationMode mode, DoubleCounting rule, bool split) {
  Assignments a;
  a.mode = mode;
  a.double_counting = rule;
  Ledger ledger(x, rule);
  std::vector<int> load(x.R, 0);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const int t = order[k];
    a.target_order.push_back(p.targets[t]);
    const int r = c.robot[k];
    if (r < 0) {
      a.unallocatable.push_back(p.targets[t]);
      continue;
    }
    const auto counted = ledger.Counted(t, r);
    Assignment s;
    s.target = p.targets[t];
    s.robot = p.robots[r];
    s.queue_position = ledger.tasks(r);
    s.rearrangements = static_cast<int>(counted.size());
    s.utility = Utility(s.rearrangements);
    std::vector<int> mine = counted;
    if (split && !counted.empty()) {
      // The robots tied with r share the objects that are in their own sets too: every
      // tied robot in turn takes the next such object, r keeps the rest.
      std::vector<int> tied;
      for (int q = 0; q < x.R; ++q) {
        if (q != r && x.feasible[t][q] && ledger.Counted(t, q).size() == counted.size())
          tied.push_back(q);
      }
      if (!tied.empty()) {
        std::map<int, std::vector<int>> share;
        std::vector<int> keep;
        std::size_t turn = 0;
        for (int o : counted) {
          // Whose turn it is, among r and the tied robots that have o in their set.
          std::vector<int> able = {r};
          for (int q : tied) {
            if (std::binary_search(x.sets[t][q].begin(), x.sets[t][q].end(), o)) able.push_back(q);
          }
          const int who = able[turn++ % able.size()];
          (who == r ? keep : share[who]).push_back(o);
        }
        for (auto& [q, objects] : share) {
          std::vector<std::string> names;
          for (int o : objects) names.push_back(x.object_names[o]);
          std::sort(names.begin(), names.end());
          s.helpers.push_back({p.robots[q], names});
          load[q] += static_cast<int>(objects.size());
        }
        mine = keep;
      }
    }
    ledger.Push(t, r);
    for (int o : counted) s.counted.push_back(x.object_names[o]);
    std::sort(s.counted.begin(), s.counted.end());
    load[r] += static_cast<int>(mine.size());
    a.combined_utility += s.utility;
    a.queues[s.robot].push_back(s.target);
    a.assignments.push_back(std::move(s));
  }
  for (int r = 0; r < x.R; ++r) a.makespan = std::max(a.makespan, load[r]);
  return a;
}

Choice Greedy(const Indexed& x, const std::vector<int>& order, DoubleCounting rule,
              SeededRandom& rng) {
  Choice c;
  Ledger ledger(x, rule);
  for (int t : order) {
    int best = -1;
    std::vector<int> tied;
    for (int r = 0; r < x.R; ++r) {
      if (!x.feasible[t][r]) continue;
      const int n = static_cast<int>(ledger.Counted(t, r).size());
      if (best < 0 || n < best) best = n, tied.clear();
      if (n == best) tied.push_back(r);
    }
    if (tied.empty()) {
      c.robot.push_back(-1);
      continue;
    }
    // Ties: a tied robot without a task; if none or all are without one, any, at random.
    std::vector<int> idle;
    for (int r : tied) {
      if (ledger.tasks(r) == 0) idle.push_back(r);
    }
    const std::vector<int>& pool = idle.empty() ? tied : idle;
    const int r = pool.size() == 1 ? pool[0] : pool[rng.Index(pool.size())];
    c.robot.push_back(r);
    ledger.Push(t, r);
  }
  return c;
}

// Branch and bound over every robot for every target, in the target order.
class Search {
 public:
  Search(const Indexed& x, const std::vector<int>& order, AllocationMode mode,
         DoubleCounting rule, long node_limit)
      : x_(x), order_(order), mode_(mode), node_limit_(node_limit), ledger_(x, rule) {}

  void Run(const Choice& start, double start_utility, int start_makespan) {
    best_ = start;
    best_utility_ = start_utility;
    best_makespan_ = start_makespan;
    current_.robot.assign(order_.size(), -1);
    std::vector<int> load(x_.R, 0);
    Visit(0, load, 0.0, 0);
  }

  const Choice& best() const { return best_; }
  long nodes() const { return nodes_; }
  bool complete() const { return nodes_ <= node_limit_; }

 private:
  bool Better(int makespan, double utility) const {
    const double eps = 1e-12;
    if (mode_ == AllocationMode::kMakespan) {
      return makespan < best_makespan_ ||
             (makespan == best_makespan_ && utility > best_utility_ + eps);
    }
    return utility > best_utility_ + eps;
  }

  void Visit(std::size_t k, std::vector<int>& load, double utility, int makespan) {
    if (++nodes_ > node_limit_) return;
    if (k == order_.size()) {
      if (Better(makespan, utility))
        best_ = current_, best_utility_ = utility, best_makespan_ = makespan;
      return;
    }
    // Bound: every remaining target at the utility it would have if every object that an
    // assigned or earlier remaining target might clear, for any robot, were cleared already
    // (the set rule's discount, never smaller than the paper rule's).
    double bound = utility;
    std::vector<bool> maybe(x_.object_names.size());
    for (std::size_t o = 0; o < maybe.size(); ++o) maybe[o] = ledger_.AnyHolds(static_cast<int>(o));
    for (std::size_t j = k; j < order_.size(); ++j) {
      const int t = order_[j];
      double u = 0;
      bool any = false;
      for (int r = 0; r < x_.R; ++r) {
        if (!x_.feasible[t][r]) continue;
        any = true;
        int n = 0;
        for (int o : x_.sets[t][r]) n += !maybe[o];
        u = std::max(u, Utility(n));
      }
      if (any) bound += u;
      for (int r = 0; r < x_.R; ++r) {
        for (int o : x_.sets[t][r]) maybe[o] = true;
      }
    }
    if (mode_ == AllocationMode::kOptimal && bound <= best_utility_ + 1e-12) return;
    if (mode_ == AllocationMode::kMakespan &&
        (makespan > best_makespan_ ||
         (makespan == best_makespan_ && bound <= best_utility_ + 1e-12))) {
      return;
    }
    const int t = order_[k];
    bool any = false;
    for (int r = 0; r < x_.R; ++r) {
      if (!x_.feasible[t][r]) continue;
      any = true;
      const int n = static_cast<int>(ledger_.Counted(t, r).size());
      ledger_.Push(t, r);
      load[r] += n;
      current_.robot[k] = r;
      Visit(k + 1, load, utility + Utility(n), std::max(makespan, load[r]));
      load[r] -= n;
      ledger_.Pop();
    }
    if (!any) {
      current_.robot[k] = -1;
      Visit(k + 1, load, utility, makespan);
    }
  }

  const Indexed& x_;
  const std::vector<int>& order_;
  AllocationMode mode_;
  long node_limit_;
  Ledger ledger_;
  Choice best_, current_;
  double best_utility_ = -1;
  int best_makespan_ = 0;
  long nodes_ = 0;
};

std::optional<AllocationError> ProblemError(const AllocationProblem& p) {
  using Kind = AllocationError::Kind;
  if (p.robots.empty()) return AllocationError{Kind::kNoRobots, "no robot to allocate to"};
  std::set<std::string> robots, targets;
  for (const auto& r : p.robots) {
    if (!robots.insert(r).second)
      return AllocationError{Kind::kDuplicateId, fmt::format("robot '{}' appears twice", r)};
  }
  for (const auto& t : p.targets) {
    if (!targets.insert(t).second)
      return AllocationError{Kind::kDuplicateId, fmt::format("target '{}' appears twice", t)};
  }
  for (const auto& [key, bid] : p.bids) {
    if (!robots.count(key.first) || !targets.count(key.second)) {
      return AllocationError{
          Kind::kUnknownBid,
          fmt::format("bid of robot '{}' for target '{}': no such robot or target", key.first,
                      key.second)};
    }
    if (p.objects.empty()) continue;
    for (const auto& o : bid.obstacles) {
      if (!p.objects.count(o)) {
        return AllocationError{
            Kind::kUnknownObject,
            fmt::format("bid of robot '{}' for target '{}' names unknown object '{}'", key.first,
                        key.second, o)};
      }
    }
  }
  return std::nullopt;
}

}  // namespace

AllocationResult Allocate(const AllocationProblem& problem, const AllocationOptions& options) {
  if (auto error = ProblemError(problem)) return *error;
  const Indexed x = Index(problem);
  std::vector<int> order(x.T);
  for (int t = 0; t < x.T; ++t) order[t] = t;
  SeededRandom rng(options.seed);
  rng.Shuffle(order);
  const DoubleCounting rule = options.double_counting;
  const Choice greedy = Greedy(x, order, rule, rng);
  if (options.mode == AllocationMode::kGreedy) {
    return Describe(problem, x, order, greedy, options.mode, rule, options.split_subtasks);
  }
  // The exact modes start from the greedy answer, so a search cut short is never worse.
  const Assignments start = Describe(problem, x, order, greedy, options.mode, rule, false);
  Search search(x, order, options.mode, rule, options.node_limit);
  search.Run(greedy, start.combined_utility, start.makespan);
  Assignments out =
      Describe(problem, x, order, search.best(), options.mode, rule, options.split_subtasks);
  out.proven = search.complete();
  out.nodes = search.nodes();
  return out;
}

int PaperRearrangements(const AllocationProblem& problem, const std::string& robot,
                        const std::string& target,
                        const std::vector<std::pair<std::string, std::string>>& earlier) {
  const auto bid = [&](const std::string& r, const std::string& t) -> const std::set<std::string>& {
    static const std::set<std::string> kNone;
    auto it = problem.bids.find({r, t});
    return it == problem.bids.end() ? kNone : it->second.obstacles;
  };
  const auto& mine = bid(robot, target);
  int n = static_cast<int>(mine.size());
  for (const auto& [r, t] : earlier) {
    for (const auto& o : bid(r, t)) n -= static_cast<int>(mine.count(o));
  }
  return n;
}

}  // namespace mrtmp::allocator
