#pragma once

/// @file
/// Motion claims and grants on the wire (topics motion/reservation and motion/grant,
/// msg::MotionReservation and msg::MotionGrants): agents write and read both, here.

#include <string>

#include "mrtmp/common/error.h"
#include "mrtmp/common/motion_claim.h"
#include "mrtmp/msg/motion.h"

namespace mrtmp::wire {

msg::MotionReservation EncodeClaim(const MotionClaim& claim);
MotionClaim DecodeClaim(const msg::MotionReservation& message);
/// Passes a claim DecodeClaim may read, else says why not (a box not finite).
Check CheckClaim(const msg::MotionReservation& message);

msg::MotionGrants EncodeGrants(const MotionGrants& grants);
MotionGrants DecodeGrants(const msg::MotionGrants& message);

}  // namespace mrtmp::wire
