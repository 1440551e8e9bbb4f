#include "mrtmp/agents/bidder.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

namespace mrtmp::agents {

Bidder::Bidder(std::string robot_id, std::uint64_t incarnation, Options options, std::mutex& mutex,
               AgentCoordinator& coord, Port& port)
    : robot_id_(std::move(robot_id)),
      incarnation_(incarnation),
      options_(std::move(options)),
      mutex_(mutex),
      coord_(coord),
      port_(port) {}

Bidder::~Bidder() = default;

void Bidder::Round(std::uint64_t round, const std::vector<std::string>& targets) {
  Scene scene;
  std::optional<RobotDescription> description;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    scene = coord_.TableScene();
    description = coord_.description();
  }
  const SceneRobot* robot = scene.FindRobot(robot_id_);
  if (!selector_ && robot && description) {
    selector_ = std::make_unique<ObstacleSelector>(std::make_shared<const RobotModel>(*description),
                                                   *robot, scene, options_.selection);
  }
  double last_alive = port_.Clock();
  for (const auto& t : targets) {
    if (port_.StopRequested()) break;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (coord_.Superseded(round)) break;
    }
    if (port_.Clock() - last_alive > options_.alive_period) {
      port_.Alive();
      last_alive = port_.Clock();
    }
    Selection s;
    if (selector_) {
      s = selector_->Select(scene, t);
    } else {
      s.target = t;
      s.reason = "no robot model to select obstacles with";
    }
    if (!port_.PublishBid(BidOf(s, round, robot_id_, incarnation_)))
      spdlog::error("could not publish the bid for {}", t);
    spdlog::info("round {}: bid for {}: {}", round, t,
                 s.feasible ? fmt::format("alpha {:.2f} beta {:.2f}, obstacles [{}]", s.alpha,
                                          s.beta, fmt::join(s.obstacles, ","))
                            : "infeasible: " + s.reason);
    std::lock_guard<std::mutex> lock(mutex_);
    coord_.RecordBid(SelectionRecord(s, round));
  }
  std::lock_guard<std::mutex> lock(mutex_);
  coord_.BiddingEnded();
}

}  // namespace mrtmp::agents
