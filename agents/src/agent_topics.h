#pragma once

// The agent process's DDS entities (AgentNode's), for its two source files.

#include "agent_node.h"
#include "mrtmp/common/dds.h"
#include "mrtmp/msg/allocationPubSubTypes.h"
#include "mrtmp/msg/executionPubSubTypes.h"
#include "mrtmp/msg/motionPubSubTypes.h"
#include "mrtmp/msg/runPubSubTypes.h"
#include "mrtmp/msg/worldPubSubTypes.h"

namespace mrtmp::agents {

// Until the agent's own participant is made: one that reads only the scene, which tells
// the work cell whose partitions the agent reads.
struct AgentNode::SceneTopics {
  explicit SceneTopics(AgentNode& node);
  dds::Participant participant;
  dds::Reader<msg::SceneInfoPubSubType> scene;
};

// Every reader of a participant must be made before it starts (Fast DDS 2.9 walks its
// reader list unlocked; Participant::Options::start_enabled): the constructor makes them
// all, and the participant starts once AgentNode holds them. Members go in reverse order
// of declaration, the participant last; a constructor that throws leaves nothing behind.
struct AgentNode::Topics {
  template <class T>
  using Reader = dds::Reader<T>;
  template <class T>
  using Writer = dds::Writer<T>;

  Topics(AgentNode& node, AgentReads cell_reads);

  AgentReads reads;  // what the cell's readers read
  dds::Identity me;
  dds::Participant participant;
  Writer<msg::AgentStatusPubSubType> status;
  Writer<msg::BidPubSubType> bid;
  Writer<msg::AssignmentAckPubSubType> ack;
  Writer<msg::TrajectoryCommandPubSubType> command;
  Writer<msg::MotionReservationPubSubType> claim;
  Writer<msg::MotionGrantsPubSubType> grants;
  Writer<msg::TaskProgressPubSubType> progress;
  Reader<msg::SceneInfoPubSubType> scene;
  Reader<msg::WorldStatusPubSubType> world_status;
  Reader<msg::RunStatusPubSubType> run;
  Reader<msg::TargetAnnouncementPubSubType> announcements;
  Reader<msg::AssignmentSetPubSubType> assignments;
  Reader<msg::ExecutionResultPubSubType> results;
  // The cell's (reads.states, reads.claims).
  Reader<msg::ObjectStatePubSubType> objects;
  Reader<msg::RobotStatePubSubType> arms;
  Reader<msg::MotionReservationPubSubType> claims;
  Reader<msg::MotionGrantsPubSubType> peer_grants;
  Reader<msg::AgentStatusPubSubType> peers;
};

}  // namespace mrtmp::agents
