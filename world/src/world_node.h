#pragma once

// The world process's DDS adapter: runs the Simulation in simulated time, hands it the
// agents' commands and publishes the WorldState, results and collisions. All behaviour
// lives in WorldState and Simulation.

#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mrtmp/common/dds.h"
#include "mrtmp/common/journal.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/trace.h"
#include "mrtmp/msg/allocation.h"
#include "mrtmp/msg/allocationPubSubTypes.h"
#include "mrtmp/msg/execution.h"
#include "mrtmp/msg/executionPubSubTypes.h"
#include "mrtmp/msg/run.h"
#include "mrtmp/msg/runPubSubTypes.h"
#include "mrtmp/msg/world.h"
#include "mrtmp/msg/worldPubSubTypes.h"
#include "mrtmp/world/simulation.h"
#include "mrtmp/world/target_ownership.h"
#include "mrtmp/world/world_state.h"

namespace mrtmp::world {

struct WorldOptions {
  std::string scene_file;
  double status_period = 0.5;  ///< s (wall) between WorldStatus heartbeats
  bool stay = false;           ///< keep serving after the run finished
  double time_scale = 1.0;     ///< simulated s per wall s; 0: as fast as the CPU allows
  double publish_rate = 30;    ///< Hz of simulated time for robot and object states
  double trace_rate = 10;      ///< world states per simulated s in the trace (--trace)
  SimulationOptions simulation;
  /// Append-only journal of the world's state at every committed change (a new world
  /// version); read back at start, so that a restarted world goes on from the last one.
  std::string journal;
};

class WorldNode : public Role {
 public:
  WorldNode(const CommonOptions& common, const WorldOptions& options);
  ~WorldNode() override;
  int Run(StopSignal& stop) override;

 private:
  void PublishScene();
  void PublishObject(std::size_t i);
  void PublishRobot(std::size_t i);
  void PublishStatus();
  void Publish(const SimEvents& events);
  void PublishResult(const ExecResult& r);
  void HandleCommands();
  nlohmann::json Report() const;
  // A `world` trace event: every object and arm as they are now.
  void TraceWorld();

  CommonOptions common_;
  WorldOptions options_;
  std::unique_ptr<WorldState> state_;
  std::unique_ptr<Simulation> sim_;

  // What the run did, for the report (simulation thread only).
  std::map<std::string, int> results_by_status_;
  std::vector<ContactEvent> collisions_;
  std::size_t collision_count_ = 0;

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
  std::deque<msg::TrajectoryCommand> commands_;              // from the reader's thread
  std::vector<std::string> lost_agents_;                     // agents gone since the last step
  std::vector<std::string> returned_agents_;                 // agents back after being gone
  std::map<std::string, msg::ExecutionResult> last_result_;  // per robot
  TargetOwnership ownership_;                                // who may pick which target
  std::unique_ptr<Journal> journal_;
  std::unique_ptr<TraceWriter> trace_;
  double traced_sim_time_ = -1;  // of the last `world` trace event
  std::uint64_t journaled_version_ = 0;
  std::string journaled_statuses_;
  std::chrono::steady_clock::time_point journaled_at_;
  // A record at a new world version: always at a commit (a command's end), at every change
  // of an object's status, holder or slot, otherwise at most every 0.5 s.
  void Journalise(bool commit);
  std::uint64_t grasps_refused_ = 0;
  std::map<std::string, std::string> last_holder_;  // object -> robot holding it ("" none)
  nlohmann::json grasps_ = nlohmann::json::array();

  dds::Identity identity_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Writer<msg::SceneInfoPubSubType>> scene_writer_;
  // The objects' and arms' states: with several tables, one writer per work cell (partition
  // "world/<cell>"), so that each agent can read its own cell's only; one writer otherwise.
  template <class PubSubType>
  struct CellWriters {
    std::map<std::vector<std::string>, std::unique_ptr<dds::Writer<PubSubType>>> by_cells;
    std::vector<dds::Writer<PubSubType>*> of;  // by object or robot index
    // The next object's or robot's writer: the one of the cells simulated with it, which
    // publishes in the scope of each (none for a single table).
    void Add(dds::Participant& participant, const std::string& topic, const dds::Identity& identity,
             const std::vector<std::string>& cells) {
      auto& w = by_cells[cells];
      if (!w) w = std::make_unique<dds::Writer<PubSubType>>(participant, topic, identity, cells);
      of.push_back(w.get());
    }
    std::uint64_t written() const {
      std::uint64_t n = 0;
      for (const auto& [cells, w] : by_cells) n += w->written();
      return n;
    }
  };
  CellWriters<msg::ObjectStatePubSubType> object_writers_;
  std::vector<CellRead> cell_reads_;  // per table: what its cell's agents read
  CellWriters<msg::RobotStatePubSubType> robot_writers_;
  // Around one table, by robot index: the ids of the robots whose arms can meet its arm
  // (internal::ArmsThatCanMeet); empty with work cells.
  std::vector<std::vector<std::string>> meets_;
  std::unique_ptr<dds::Writer<msg::WorldStatusPubSubType>> status_writer_;
  std::unique_ptr<dds::Writer<msg::ExecutionResultPubSubType>> result_writer_;
  std::unique_ptr<dds::Writer<msg::CollisionEventPubSubType>> contact_writer_;
  std::unique_ptr<dds::Reader<msg::AgentStatusPubSubType>> agent_reader_;
  std::unique_ptr<dds::Reader<msg::RunStatusPubSubType>> run_reader_;
  std::unique_ptr<dds::Reader<msg::AssignmentSetPubSubType>> assignment_reader_;
  std::unique_ptr<dds::Reader<msg::TrajectoryCommandPubSubType>> command_reader_;
};

}  // namespace mrtmp::world
