#pragma once

/// @file
/// An agent process's configuration (`mrtmp-agent`'s options), and what its parts take
/// from it.

#include <string>

#include "mrtmp/agents/agent_worker.h"
#include "mrtmp/agents/obstacle_selection.h"

namespace mrtmp::agents {

struct AgentOptions {
  double wait = 30.0;  ///< s to wait for the world and the allocator before giving up
  std::string task_domain = "mrtmp://domains/clutter.yaml";  ///< the AND/OR graph domain
  /// s a motion claim waits for the other agents' grants before it is withdrawn and the
  /// motion planned again (MotionClaims).
  double grant_timeout = 5.0;
  double plan_budget = 2.0;  ///< s per transit plan
  /// The grasp families the hand tries: all (side, then from above) or the paper's side
  /// grasps only. Obstacle selection (the bids) always uses side grasps (paper sec. 3.1).
  motion::GraspSet grasps = motion::GraspSet::kAll;
  std::string checker = "fcl";     ///< MotionLayerOptions::checker
  double corner_deviation = 0.05;  ///< MotionLayerOptions::corner_deviation
  std::string ik = "closed";       ///< closed (closed form where the arm has one) or numeric
  /// s the worker thread may show no sign of progress before the agent gives itself up
  /// (0: never); see WorkerWatchdog.
  double worker_timeout = 30.0;

  /// The worker's motion layer.
  AgentWorker::Options Worker() const;
  /// The bids' obstacle selection (sec. 3.1).
  ObstacleSelectionOptions Selection() const;
};

}  // namespace mrtmp::agents
