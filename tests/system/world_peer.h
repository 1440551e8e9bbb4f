#pragma once

// A test participant that plays an agent (or anyone else) against a world process, and
// commands for robot r1 of deploy/scenes/two_pandas_example.yaml.

#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "mrtmp/common/dds.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/process.h"
#include "mrtmp/msg/execution.h"
#include "mrtmp/msg/executionPubSubTypes.h"
#include "mrtmp/msg/topics.h"
#include "mrtmp/msg/world.h"
#include "mrtmp/msg/worldPubSubTypes.h"

namespace mrtmp::test {

// A participant in the test process that plays an agent (or anyone else).
struct Peer {
  /// With `security_dir`, the participant authenticates as `security_identity` there.
  explicit Peer(int domain, const std::string& sender, int role = msg::ROLE_AGENT,
                const std::string& security_dir = "",
                const std::string& security_identity = "observer") {
    CommonOptions common;
    common.domain_id = domain;
    common.qos_profile = DefaultQosProfile();
    common.topic_qos = DefaultTopicQos();
    common.security_dir = security_dir;
    participant = std::make_unique<dds::Participant>(
        dds::ParticipantOptionsFor(common, "test-" + sender, security_identity));
    identity = {msg::SCHEMA_VERSION, role, sender, RandomIncarnation()};
  }

  /// `arm_partitions`: read only the arms' states the world writes there ("world/reach/r1");
  /// empty: every arm's.
  void ReadWorld(const std::vector<std::string>& arm_partitions = {}) {
    const dds::ReaderChecks from_world{msg::SCHEMA_VERSION, {msg::ROLE_WORLD}};
    objects = std::make_unique<dds::Reader<msg::ObjectStatePubSubType>>(
        *participant, topic::WORLD_OBJECT, from_world,
        [this](const msg::ObjectState& m, const auto&) {
          std::lock_guard<std::mutex> lock(mutex);
          object[m.object_id().to_string()] = m;
        });
    robots = std::make_unique<dds::Reader<msg::RobotStatePubSubType>>(
        *participant, topic::ROBOT_STATE, from_world,
        [this](const msg::RobotState& m, const auto&) {
          std::lock_guard<std::mutex> lock(mutex);
          robot[m.robot_id().to_string()] = m;
          if (m.activity() == msg::ROBOT_EXECUTING)
            executing_samples[m.robot_id().to_string()].push_back(m.sim_time());
        },
        nullptr, nullptr, arm_partitions);
    results = std::make_unique<dds::Reader<msg::ExecutionResultPubSubType>>(
        *participant, topic::EXEC_RESULT, from_world,
        [this](const msg::ExecutionResult& m, const auto&) {
          std::lock_guard<std::mutex> lock(mutex);
          result[m.request_id()] = m;
        });
    contacts = std::make_unique<dds::Reader<msg::CollisionEventPubSubType>>(
        *participant, topic::WORLD_CONTACT, from_world,
        [this](const msg::CollisionEvent& m, const auto&) {
          std::lock_guard<std::mutex> lock(mutex);
          collision.push_back(m);
        });
  }

  bool Wait(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
    using namespace std::chrono_literals;
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (pred()) return true;
      }
      std::this_thread::sleep_for(20ms);
    }
    std::lock_guard<std::mutex> lock(mutex);
    return pred();
  }

  std::unique_ptr<dds::Participant> participant;
  dds::Identity identity;
  std::mutex mutex;
  std::map<std::string, msg::ObjectState> object;
  std::map<std::string, msg::RobotState> robot;
  std::map<std::string, std::vector<double>>
      executing_samples;  // sim times of states while executing
  std::map<std::uint64_t, msg::ExecutionResult> result;
  std::vector<msg::CollisionEvent> collision;
  std::unique_ptr<dds::Reader<msg::ObjectStatePubSubType>> objects;
  std::unique_ptr<dds::Reader<msg::RobotStatePubSubType>> robots;
  std::unique_ptr<dds::Reader<msg::ExecutionResultPubSubType>> results;
  std::unique_ptr<dds::Reader<msg::CollisionEventPubSubType>> contacts;
};

// r1 moves from the home pose by `dq` (joint vector offsets) in `seconds`, on a straight
// line in joint space.
inline msg::TrajectoryCommand MoveFromHome(std::uint64_t request, const std::vector<double>& dq,
                                           double seconds) {
  msg::TrajectoryCommand c;
  c.robot_id("r1");
  c.agent_epoch(1);
  c.request_id(request);
  for (int j = 1; j <= 7; ++j) c.joint_names().push_back("panda_joint" + std::to_string(j));
  const std::vector<double> home = {0, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398};
  const int n = static_cast<int>(std::ceil(seconds / 0.1));
  for (int k = 0; k <= n; ++k) {
    msg::JointWaypoint w;
    w.time_from_start(seconds * k / n);
    std::vector<double> q = home;
    for (std::size_t j = 0; j < q.size(); ++j) q[j] += dq[j] * k / n;
    w.positions(q);
    c.waypoints().push_back(w);
  }
  return c;
}

// r1 turns its first joint by `dq` in 1 s, from the home pose.
inline msg::TrajectoryCommand TurnJoint1(std::uint64_t request, double dq) {
  return MoveFromHome(request, {dq, 0, 0, 0, 0, 0, 0}, 1.0);
}

}  // namespace mrtmp::test
