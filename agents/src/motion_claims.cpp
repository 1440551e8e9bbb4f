#include "mrtmp/agents/motion_claims.h"

#include <algorithm>
#include <tuple>

namespace mrtmp::agents {

namespace {

Eigen::AlignedBox3d Bound(const std::vector<Eigen::AlignedBox3d>& boxes) {
  Eigen::AlignedBox3d out;  // empty
  for (const auto& b : boxes) out.extend(b);
  return out;
}

}  // namespace

bool Overlap(const MotionClaim& a, const MotionClaim& b) {
  // Claims hold up to 1024 boxes each: only the boxes of each inside the other's bound
  // are compared pairwise.
  const Eigen::AlignedBox3d bound_a = Bound(a.boxes), bound_b = Bound(b.boxes);
  if (!bound_a.intersects(bound_b)) return false;
  std::vector<const Eigen::AlignedBox3d*> near_b;
  for (const auto& y : b.boxes) {
    if (y.intersects(bound_a)) near_b.push_back(&y);
  }
  for (const auto& x : a.boxes) {
    if (!x.intersects(bound_b)) continue;
    for (const auto* y : near_b) {
      if (x.intersects(*y)) return true;
    }
  }
  return false;
}

MotionClaims::MotionClaims(std::string robot, std::uint64_t epoch)
    : robot_(std::move(robot)), epoch_(epoch) {
  own_.ref = {robot_, epoch_, 0};
}

void MotionClaims::Expect(const std::vector<std::string>& robots) {
  for (const auto& r : robots) {
    if (r != robot_) expected_.insert(r);
  }
}

void MotionClaims::Forget(const std::string& robot) { expected_.erase(robot); }

void MotionClaims::SetSilent(const std::string& robot, bool silent) {
  if (silent) {
    silent_.insert(robot);
  } else {
    silent_.erase(robot);
  }
}

std::vector<std::string> MotionClaims::Unheard() const {
  std::vector<std::string> out;
  for (const auto& r : expected_) {
    if (!claims_.count(r) && !grants_.count(r)) out.push_back(r);
  }
  return out;
}

const MotionClaim& MotionClaims::Claim(std::vector<Eigen::AlignedBox3d> boxes, double valid_from,
                                       double valid_until) {
  ++revision_;
  own_.ref.request += 1;
  own_.stamp = ++clock_;
  own_.released = false;
  own_.executing = false;
  own_.boxes = std::move(boxes);
  own_.valid_from = valid_from;
  own_.valid_until = valid_until;
  return own_;
}

MotionClaims::Decision MotionClaims::TryExecute() {
  Decision d = Decide();
  if (d.verdict == Verdict::kGo) {
    ++revision_;
    own_.executing = true;
  }
  return d;
}

bool MotionClaims::Current(const std::string& robot, std::uint64_t epoch) {
  std::set<std::uint64_t>& retired = retired_[robot];
  if (retired.count(epoch)) return false;
  // What is known of the robot, from another incarnation: that one is over.
  const auto retire = [&](std::uint64_t e) {
    if (e != epoch) retired.insert(e);
  };
  if (auto c = claims_.find(robot); c != claims_.end()) {
    retire(c->second.ref.epoch);
    if (c->second.ref.epoch != epoch) claims_.erase(c);
  }
  if (auto g = grants_.find(robot); g != grants_.end()) {
    retire(g->second.epoch);
    if (g->second.epoch != epoch) grants_.erase(g);
  }
  return true;
}

void MotionClaims::Release(std::uint64_t world_version) {
  ++revision_;
  own_.world_version = world_version;
  own_.released = true;
  own_.executing = false;
  own_.boxes.clear();
}

bool MotionClaims::First(const MotionClaim& a, const MotionClaim& b) {
  return std::tie(a.stamp, a.ref.robot) < std::tie(b.stamp, b.ref.robot);
}

bool MotionClaims::Grants(const MotionClaim& theirs) const {
  if (own_.released || !Overlap(own_, theirs)) return true;
  return !own_.executing && !First(own_, theirs);
}

MotionGrants MotionClaims::Grants() const {
  MotionGrants g;
  g.robot = robot_;
  g.epoch = epoch_;
  g.clock = clock_;
  for (const auto& [robot, c] : claims_) {
    if (!c.released && Grants(c)) g.grants.push_back(c.ref);
  }
  return g;
}

std::optional<MotionGrants> MotionClaims::GrantsToPublish(bool always) {
  // Nothing they depend on changed: no need to compute them.
  if (!always && offered_at_ == revision_) return std::nullopt;
  offered_at_ = revision_;
  MotionGrants g = Grants();
  if (!always && g.grants == published_) return std::nullopt;
  return g;
}

void MotionClaims::GrantsPublished(const MotionGrants& grants, bool sent) {
  if (sent) {
    published_ = grants.grants;
  } else {
    offered_at_.reset();  // offered again next time
  }
}

void MotionClaims::OnClaim(const MotionClaim& claim) {
  ++revision_;
  const std::string& r = claim.ref.robot;
  if (r == robot_ || !Current(r, claim.ref.epoch)) return;
  See(claim.stamp);
  claims_[r] = claim;
}

void MotionClaims::OnGrants(const MotionGrants& grants) {
  ++revision_;
  if (grants.robot == robot_ || !Current(grants.robot, grants.epoch)) return;
  See(grants.clock);
  grants_[grants.robot] = grants;
}

void MotionClaims::OnGone(const std::string& robot, std::uint64_t epoch) {
  ++revision_;
  retired_[robot].insert(epoch);
  bool newer = false;  // a later incarnation is known: it is still waited for
  if (auto c = claims_.find(robot); c != claims_.end()) {
    if (c->second.ref.epoch == epoch) {
      claims_.erase(c);
    } else {
      newer = true;
    }
  }
  if (auto g = grants_.find(robot); g != grants_.end()) {
    if (g->second.epoch == epoch) {
      grants_.erase(g);
    } else {
      newer = true;
    }
  }
  if (!newer) expected_.erase(robot);
}

MotionClaims::Decision MotionClaims::Decide() const {
  Decision d;
  for (const auto& [robot, c] : claims_) {
    if (c.released || !Overlap(own_, c)) continue;
    if (c.executing || First(c, own_)) {
      d.verdict = Verdict::kYield;
      d.first = c.ref;
      return d;
    }
  }
  std::set<std::string> peers = expected_;
  for (const auto& [robot, c] : claims_) peers.insert(robot);
  for (const auto& [robot, g] : grants_) peers.insert(robot);
  for (const auto& p : peers) {
    if (silent_.count(p)) continue;
    auto g = grants_.find(p);
    if (g == grants_.end() ||
        std::find(g->second.grants.begin(), g->second.grants.end(), own_.ref) ==
            g->second.grants.end())
      d.waiting_for.push_back(p);
  }
  d.verdict = d.waiting_for.empty() ? Verdict::kGo : Verdict::kWait;
  return d;
}

std::uint64_t MotionClaims::ReleasedAt(const std::string& robot) const {
  auto c = claims_.find(robot);
  return c != claims_.end() && c->second.released ? c->second.world_version : 0;
}

bool MotionClaims::Holds(const ClaimRef& ref) const {
  auto c = claims_.find(ref.robot);
  return c != claims_.end() && c->second.ref == ref && !c->second.released;
}

}  // namespace mrtmp::agents
