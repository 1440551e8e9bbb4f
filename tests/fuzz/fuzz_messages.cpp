// libFuzzer target: bytes from the network as samples of every topic type. The first byte
// picks the type; the rest is the serialized payload (CDR with its encapsulation header),
// decoded through the same hardened type support every Reader registers
// (dds::HardenedType). Properties: decoding never throws or crashes; whatever decodes
// encodes again to bytes that decode to the same bytes; and where a message validator
// (wire/convert.h, wire/world_state.h) passes, converting succeeds; every one of the wire
// library's decoders takes whatever decodes.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "mrtmp/common/dds.h"
#include "mrtmp/wire/allocation.h"
#include "mrtmp/wire/convert.h"
#include "mrtmp/wire/execution.h"
#include "mrtmp/wire/motion_claims.h"
#include "mrtmp/wire/run_status.h"
#include "mrtmp/wire/world_state.h"
#include "mrtmp/msg/allocationPubSubTypes.h"
#include "mrtmp/msg/executionPubSubTypes.h"
#include "mrtmp/msg/motionPubSubTypes.h"
#include "mrtmp/msg/runPubSubTypes.h"
#include "mrtmp/msg/worldPubSubTypes.h"

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;
using namespace mrtmp;

template <class Msg>
void CheckFields(const Msg&) {}

void CheckFields(const msg::ObjectState& m) {
  if (wire::CheckShape(m.shape())) (void)wire::ShapeFromMsg(m.shape());
  if (wire::CheckPose(m.pose())) {
    const Pose X = wire::PoseFromMsg(m.pose());
    if (!X.matrix().allFinite()) std::abort();
  }
  if (wire::CheckObject(m)) {
    if (!wire::DecodeObject(m).object.X_WO.matrix().allFinite()) std::abort();
  }
}
void CheckFields(const msg::RobotState& m) { (void)wire::DecodeArm(m); }
void CheckFields(const msg::WorldStatus& m) { (void)wire::DecodeClock(m); }
void CheckFields(const msg::TrajectoryCommand& m) { (void)wire::DecodeCommand(m); }
void CheckFields(const msg::ExecutionResult& m) { (void)wire::DecodeResult(m); }
void CheckFields(const msg::CollisionEvent& m) { (void)wire::DecodeCollision(m); }
void CheckFields(const msg::RunStatus& m) { (void)wire::DecodeRunStatus(m); }
void CheckFields(const msg::AssignmentAck& m) { (void)wire::DecodeAck(m); }
void CheckFields(const msg::TargetRequest& m) { (void)wire::DecodeTargetRequest(m); }
void CheckFields(const msg::TargetReply& m) { (void)wire::DecodeTargetReply(m); }

void CheckFields(const msg::Bid& m) {
  (void)wire::CheckOwnRobot(m);
  (void)wire::DecodeBid(m);
}
void CheckFields(const msg::TargetAnnouncement& m) { (void)wire::DecodeAnnouncement(m); }
void CheckFields(const msg::AssignmentSet& m) { (void)wire::DecodeAssignment(m); }
void CheckFields(const msg::TaskProgress& m) { (void)wire::DecodeProgress(m); }
void CheckFields(const msg::MotionGrants& m) { (void)wire::DecodeGrants(m); }
void CheckFields(const msg::MotionReservation& m) {
  if (wire::CheckClaim(m)) (void)wire::DecodeClaim(m);
}
void CheckFields(const msg::AgentStatus& m) {
  (void)wire::CheckOwnRobot(m);
  (void)wire::DecodeAgentStatus(m);
}

template <class Type>
void Decode(const std::uint8_t* data, std::size_t size) {
  mrtmp::dds::HardenedType<Type> type;
  SerializedPayload_t in(static_cast<std::uint32_t>(size));
  if (size) std::memcpy(in.data, data, size);
  in.length = static_cast<std::uint32_t>(size);
  typename Type::type msg;
  if (!type.deserialize(&in, &msg)) return;
  CheckFields(msg);
  // Encode what was decoded, decode it again, encode again: the bytes must agree (bytes,
  // not values: a NaN is not equal to itself).
  const auto encode = [&](typename Type::type& m, std::vector<std::uint8_t>& out) {
    SerializedPayload_t p(type.getSerializedSizeProvider(&m)());
    try {
      if (!type.serialize(&m, &p)) return false;
    } catch (...) {
      return false;  // decoded past an IDL bound: it cannot be written back
    }
    out.assign(p.data, p.data + p.length);
    return true;
  };
  std::vector<std::uint8_t> once, twice;
  if (!encode(msg, once)) return;
  SerializedPayload_t again(static_cast<std::uint32_t>(once.size()));
  std::memcpy(again.data, once.data(), once.size());
  again.length = static_cast<std::uint32_t>(once.size());
  typename Type::type back;
  if (!type.deserialize(&again, &back)) std::abort();
  if (!encode(back, twice) || once != twice) std::abort();
}

using Decoder = void (*)(const std::uint8_t*, std::size_t);
const Decoder kDecoders[] = {
    Decode<msg::TargetAnnouncementPubSubType>, Decode<msg::BidPubSubType>,
    Decode<msg::AssignmentSetPubSubType>,      Decode<msg::AssignmentAckPubSubType>,
    Decode<msg::TaskProgressPubSubType>,       Decode<msg::TargetRequestPubSubType>,
    Decode<msg::TargetReplyPubSubType>,        Decode<msg::TrajectoryCommandPubSubType>,
    Decode<msg::ExecutionResultPubSubType>,    Decode<msg::CollisionEventPubSubType>,
    Decode<msg::MotionReservationPubSubType>,  Decode<msg::AgentStatusPubSubType>,
    Decode<msg::RunStatusPubSubType>,          Decode<msg::ObjectStatePubSubType>,
    Decode<msg::SceneInfoPubSubType>,          Decode<msg::WorldStatusPubSubType>,
    Decode<msg::RobotStatePubSubType>,         Decode<msg::MotionGrantsPubSubType>,
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  constexpr std::size_t kTypes = sizeof(kDecoders) / sizeof(kDecoders[0]);
  kDecoders[data[0] % kTypes](data + 1, size - 1);
  return 0;
}
