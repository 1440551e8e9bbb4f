#pragma once

/// @file
/// An agent's bidding (paper sec. 3.1-3.2): obstacle selection for every target of a
/// round, each bid published as soon as it is made. Nothing here knows about DDS: the
/// process gives the bidder its coordinator behind the lock it holds around it, and a
/// Port for what leaves the agent.

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mrtmp/agents/agent_coordinator.h"
#include "mrtmp/agents/obstacle_selection.h"

namespace mrtmp::agents {

/// Not thread-safe: one thread (the agent's coordination loop) bids. Obstacle selection
/// runs outside the lock (it takes a while); the coordinator is read and told under it.
class Bidder {
 public:
  /// What the bidder asks of its process; never called with the lock held.
  class Port {
   public:
    virtual ~Port() = default;
    /// Sends a bid to the allocator; false when it could not be sent.
    virtual bool PublishBid(const ObstacleBid& bid) = 0;
    /// The agent's sign of life while bidding lasts, about once a period (the allocator
    /// takes an agent silent for long for hung).
    virtual void Alive() = 0;
    /// A stop was asked for (a signal).
    virtual bool StopRequested() const = 0;
    /// Seconds on a monotonic clock.
    virtual double Clock() const = 0;
  };

  struct Options {
    ObstacleSelectionOptions selection;
    double alive_period = 1.0;  ///< s between two Alive calls while bidding
  };

  /// `mutex` guards `coord`; both, and `port`, must outlive the bidder.
  Bidder(std::string robot_id, std::uint64_t incarnation, Options options, std::mutex& mutex,
         AgentCoordinator& coord, Port& port);
  ~Bidder();

  /// Bids for `targets` of `round` in order against the table as the coordinator knows it
  /// now (AgentCoordinator::TableScene). A stop, or a newer round (Superseded), ends it;
  /// each bid is recorded (RecordBid), and at the end BiddingEnded. The selector is made at the
  /// first round that knows this robot's description; without one every bid is infeasible, saying
  /// so.
  void Round(std::uint64_t round, const std::vector<std::string>& targets);

 private:
  std::string robot_id_;
  std::uint64_t incarnation_;
  Options options_;
  std::mutex& mutex_;
  AgentCoordinator& coord_;
  Port& port_;
  std::unique_ptr<ObstacleSelector> selector_;
};

}  // namespace mrtmp::agents
