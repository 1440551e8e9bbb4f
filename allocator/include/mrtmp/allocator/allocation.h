#pragma once

/// @file
/// Utility-based task allocation (paper sec. 3.2), ST-SR-TA: every target goes to one
/// robot, a robot runs one task at a time and its tasks queue (T >= R).
///
/// The utility of robot r for target t is U = 1 / (1 + O^c), where O^c counts the objects
/// r must re-arrange for t (its obstacle selection, sec. 3.1) less those an earlier
/// assigned task will have re-arranged before this one starts (double counting). Which
/// earlier tasks count is the DoubleCounting rule:
/// - kPaper (default), the paper's equation (1): every earlier task of r (intra-robot),
///   and another robot's earlier task only when it is done before r's task starts
///   (inter-robot: the paper's T', tasks that begin once every robot holds one). Queue
///   positions generalise that to any R and later rounds: r's task at position p of its
///   queue discounts other robots' tasks at positions below p; a robot's first task gets
///   no inter-robot discount, since every robot's first task runs at the same time.
/// - kSet: every earlier assigned task, whichever robot runs it and when.
/// Both subtract the union of the earlier sets, not each intersection one by one as
/// equation (1) writes it, which over-subtracts when an object lies in several earlier
/// sets (and can go negative); PaperRearrangements computes that literal form.
///
/// Modes:
/// - kGreedy, the paper's: targets in a seeded random order; each to the robot with the
///   largest U; on a tie to a tied robot without a task yet, otherwise (all tied robots
///   have tasks, or none has) to a tied robot drawn at random (seeded).
/// - kOptimal: the assignment that maximises the combined utility sum U (equation 4) for
///   the same target order, found exactly by branch and bound; beyond `node_limit`
///   search nodes it returns the best assignment found, marked not proven.
/// - kMakespan: minimises the largest number of re-arrangements any one robot must make
///   (the proxy for the finishing time the paper leaves out), then maximises sum U.

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <variant>
#include <vector>

namespace mrtmp::allocator {

/// What one robot's obstacle selection found for one target.
struct Bid {
  bool feasible = false;            ///< some side grasp of the target is reachable
  std::set<std::string> obstacles;  ///< O(r, t): objects to re-arrange first
};

struct AllocationProblem {
  std::vector<std::string> robots;
  std::vector<std::string> targets;
  /// bids[{robot, target}]; a missing bid counts as infeasible (the robot did not answer).
  std::map<std::pair<std::string, std::string>, Bid> bids;
  /// The scene's object ids; when not empty, a bid naming another object is an error.
  std::set<std::string> objects;
};

enum class AllocationMode { kGreedy, kOptimal, kMakespan };
/// Which earlier tasks' objects a task's O^c leaves out (see the file comment).
enum class DoubleCounting { kPaper, kSet };
/// "paper", "set".
const char* DoubleCountingName(DoubleCounting rule);
/// "greedy", "optimal", "makespan".
const char* AllocationModeName(AllocationMode mode);

struct AllocationOptions {
  AllocationMode mode = AllocationMode::kGreedy;
  std::uint64_t seed = 1;     ///< target order and random tie breaks
  long node_limit = 100'000;  ///< search nodes of kOptimal and kMakespan
  DoubleCounting double_counting = DoubleCounting::kPaper;
  /// Multi-robot allocatability (paper sec. 3.3, left out there): when another robot has
  /// the same utility for a target as the robot it goes to, the objects both would have
  /// to move are shared out between them; the named robot still picks the target.
  bool split_subtasks = false;
};

struct Assignment {
  std::string target;
  std::string robot;
  int queue_position = 0;            ///< 0: the robot's first task
  int rearrangements = 0;            ///< O^c
  double utility = 0;                ///< 1 / (1 + O^c)
  std::vector<std::string> counted;  ///< the objects O^c counts
  /// With split_subtasks: the helpers and the objects each clears before the named robot
  /// picks the target (removed from the named robot's share).
  std::vector<std::pair<std::string, std::vector<std::string>>> helpers;
};

struct Assignments {
  AllocationMode mode = AllocationMode::kGreedy;
  DoubleCounting double_counting = DoubleCounting::kPaper;
  std::vector<std::string> target_order;  ///< the order targets were considered in
  std::vector<Assignment> assignments;    ///< in target_order, unallocatable left out
  std::map<std::string, std::vector<std::string>> queues;  ///< robot -> its targets in order
  std::vector<std::string> unallocatable;                  ///< targets no robot can reach
  double combined_utility = 0;                             ///< sum U (equation 4)
  int makespan = 0;                                        ///< most re-arrangements of one robot
  bool proven = true;  ///< false: a search stopped at its node limit
  long nodes = 0;      ///< search nodes visited (kOptimal, kMakespan)
};

struct AllocationError {
  enum class Kind {
    kNoRobots,       ///< the problem has no robot
    kDuplicateId,    ///< a robot or a target appears twice
    kUnknownBid,     ///< a bid for a robot or a target that is not in the problem
    kUnknownObject,  ///< a bid names an object that is not in the scene
  };
  Kind kind;
  std::string message;  ///< names the robot, target or object
};

using AllocationResult = std::variant<Assignments, AllocationError>;

/// Allocates the problem's targets. Deterministic for a given seed.
AllocationResult Allocate(const AllocationProblem& problem, const AllocationOptions& options = {});

/// The paper's equation (1) for robot r and target t given the earlier assignments (in
/// order): |O(r,t)| minus every pairwise intersection with an earlier assigned set.
int PaperRearrangements(const AllocationProblem& problem, const std::string& robot,
                        const std::string& target,
                        const std::vector<std::pair<std::string, std::string>>& earlier);

}  // namespace mrtmp::allocator
