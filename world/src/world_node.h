#pragma once

// The world process's DDS adapter: publishes the WorldState on the world topics and
// listens to the agents and the run status. All behaviour lives in WorldState.

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <nlohmann/json.hpp>

#include "mrtmp/common/dds.h"
#include "mrtmp/common/process.h"
#include "mrtmp/msg/run.h"
#include "mrtmp/msg/runPubSubTypes.h"
#include "mrtmp/msg/world.h"
#include "mrtmp/msg/worldPubSubTypes.h"
#include "mrtmp/world/world_state.h"

namespace mrtmp::world {

struct WorldOptions {
  std::string scene_file;
  double status_period = 0.5;  ///< s between WorldStatus heartbeats
  bool stay = false;           ///< keep serving after the run finished
};

class WorldNode : public Role {
 public:
  WorldNode(const CommonOptions& common, const WorldOptions& options);
  ~WorldNode() override;
  int Run(StopSignal& stop) override;

 private:
  void PublishScene();
  void PublishObjects();
  void PublishRobots();
  void PublishStatus();
  nlohmann::json Report() const;

  CommonOptions common_;
  WorldOptions options_;
  std::unique_ptr<WorldState> state_;

  // Declared before the DDS entities: their callbacks use it, so it must outlive them.
  mutable std::mutex mutex_;
  StopSignal finished_;  // set when the allocator says the run is over
  struct AgentSeen {
    std::uint64_t epoch = 0;
    bool scene_complete = false;
    std::string digest;
    bool alive = true;
  };
  std::map<std::string, AgentSeen> agents_;
  nlohmann::json run_outcome_;
  bool allocator_alive_ = false;
  std::string started_at_;

  dds::Identity identity_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Writer<msg::SceneInfoPubSubType>> scene_writer_;
  std::unique_ptr<dds::Writer<msg::ObjectStatePubSubType>> object_writer_;
  std::unique_ptr<dds::Writer<msg::RobotStatePubSubType>> robot_writer_;
  std::unique_ptr<dds::Writer<msg::WorldStatusPubSubType>> status_writer_;
  std::unique_ptr<dds::Reader<msg::AgentStatusPubSubType>> agent_reader_;
  std::unique_ptr<dds::Reader<msg::RunStatusPubSubType>> run_reader_;
};

}  // namespace mrtmp::world
