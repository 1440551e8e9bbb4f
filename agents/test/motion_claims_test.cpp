// The motion-claim rule (MotionClaims): the basic exchanges, then many agents over a
// network that delays, drops (all but each writer's newest message) and reorders across
// writers, with agents that hang or crash and restart: never two overlapping motions at
// once, never a deadlock.
#include "mrtmp/agents/motion_claims.h"

#include <random>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

namespace mrtmp::agents {
namespace {

// Seeds of the randomised simulations: under a sanitizer fewer (still 2 to 5 agents).
constexpr std::uint64_t kClaimSimSeeds = MRTMP_TEST_SANITIZED ? 4 : 12;

using Verdict = MotionClaims::Verdict;

Eigen::AlignedBox3d Cell(int k) {
  return {Eigen::Vector3d(k, 0, 0), Eigen::Vector3d(k + 0.9, 1, 1)};
}

// Two agents that hear each other at once.
struct Pair {
  MotionClaims a{"a", 1}, b{"b", 2};
  Pair() {
    a.Expect({"b"});
    b.Expect({"a"});
    Sync();
  }
  void Sync() {
    for (int k = 0; k < 2; ++k) {
      a.OnClaim(b.own());
      a.OnGrants(b.Grants());
      b.OnClaim(a.own());
      b.OnGrants(a.Grants());
    }
  }
};

TEST(MotionClaimsTest, AClaimMovesOnlyOnceEveryPeerGrantsIt) {
  MotionClaims a("a", 1);
  a.Expect({"b"});
  a.Claim({Cell(0)});
  // b was never heard of: it might be moving.
  EXPECT_EQ(a.Decide().verdict, Verdict::kWait);
  EXPECT_EQ(a.Decide().waiting_for, std::vector<std::string>{"b"});
  MotionClaims b("b", 2);
  b.OnClaim(a.own());
  ASSERT_EQ(b.Grants().grants.size(), 1u);
  EXPECT_EQ(b.Grants().grants[0], a.own().ref);
  a.OnGrants(b.Grants());
  EXPECT_EQ(a.Decide().verdict, Verdict::kGo);
}

TEST(MotionClaimsTest, GrantsArePublishedWhenTheyChangeAndAgainWhenSendingFailed) {
  MotionClaims a("a", 1), b("b", 2);
  auto g = b.GrantsToPublish(true);  // the first message: resting, granting nothing
  ASSERT_TRUE(g);
  EXPECT_TRUE(g->grants.empty());
  b.GrantsPublished(*g, true);
  EXPECT_FALSE(b.GrantsToPublish());  // nothing heard since
  a.Claim({Cell(0)});
  b.OnClaim(a.own());
  g = b.GrantsToPublish();
  ASSERT_TRUE(g);
  ASSERT_EQ(g->grants.size(), 1u);
  EXPECT_EQ(g->grants[0], a.own().ref);
  b.GrantsPublished(*g, false);  // the writer refused them
  g = b.GrantsToPublish();
  ASSERT_TRUE(g) << "grants that did not go out are offered again";
  b.GrantsPublished(*g, true);
  EXPECT_FALSE(b.GrantsToPublish());
  b.OnClaim(a.own());  // the same claim again: the grants stay the same
  EXPECT_FALSE(b.GrantsToPublish());
  EXPECT_TRUE(b.GrantsToPublish(true)) << "always: a heartbeat";
  a.Release();
  b.OnClaim(a.own());
  g = b.GrantsToPublish();
  ASSERT_TRUE(g);
  EXPECT_TRUE(g->grants.empty());
}

TEST(MotionClaimsTest, OfTwoOverlappingClaimsTheFirstGoesAndTheOtherYields) {
  Pair p;
  p.a.Claim({Cell(0)});
  p.Sync();  // b saw a's claim before making its own: b's comes later
  p.b.Claim({Cell(0)});
  p.Sync();
  EXPECT_EQ(p.a.Decide().verdict, Verdict::kGo);
  const auto d = p.b.Decide();
  EXPECT_EQ(d.verdict, Verdict::kYield);
  EXPECT_EQ(d.first, p.a.own().ref);
  // While a's is held, b's gets no grant from a.
  EXPECT_TRUE(p.a.Grants().grants.empty());
  EXPECT_EQ(p.a.TryExecute().verdict, Verdict::kGo);
  p.a.Release(42);  // a's arm seen at rest in world version 42
  p.Sync();
  EXPECT_FALSE(p.b.Holds(p.a.own().ref));
  EXPECT_EQ(p.b.ReleasedAt("a"), 42u);
  EXPECT_EQ(p.b.Decide().verdict, Verdict::kGo);
}

TEST(MotionClaimsTest, ClaimsThatDoNotOverlapGoTogether) {
  Pair p;
  p.a.Claim({Cell(0)});
  p.b.Claim({Cell(2)});
  p.Sync();
  EXPECT_EQ(p.a.Decide().verdict, Verdict::kGo);
  EXPECT_EQ(p.b.Decide().verdict, Verdict::kGo);
}

TEST(MotionClaimsTest, AnExecutingClaimIsYieldedToWhateverItsStamp) {
  Pair p;
  p.a.Claim({Cell(0)});
  p.Sync();
  ASSERT_EQ(p.a.TryExecute().verdict, Verdict::kGo);
  // A restarted b, whose clock starts again, claims with an earlier stamp.
  MotionClaims b2("b", 3);
  b2.Expect({"a"});
  b2.Claim({Cell(0)});
  p.a.OnClaim(b2.own());
  p.a.OnGrants(b2.Grants());
  b2.OnClaim(p.a.own());
  b2.OnGrants(p.a.Grants());
  EXPECT_TRUE(p.a.Grants().grants.empty());  // a moves: no grant for b's overlap
  EXPECT_EQ(b2.Decide().verdict, Verdict::kYield);
}

TEST(MotionClaimsTest, AGonePeerIsNoLongerWaitedForAndANewIncarnationVoidsTheOldGrants) {
  Pair p;
  p.a.Claim({Cell(0)});
  p.b.OnClaim(p.a.own());
  p.a.OnGone("b", 2);
  EXPECT_EQ(p.a.Decide().verdict, Verdict::kGo);
  // b comes back: waited for again, and what its last incarnation granted counts no more.
  MotionClaims b("b", 4);
  p.a.OnGrants(p.b.Grants());  // a late message of the gone one
  p.a.OnClaim(b.own());
  EXPECT_EQ(p.a.Decide().verdict, Verdict::kWait);
  b.OnClaim(p.a.own());
  p.a.OnGrants(b.Grants());
  EXPECT_EQ(p.a.Decide().verdict, Verdict::kGo);
}

TEST(MotionClaimsTest, OnceItGoesAClaimGrantsNoOverlapEvenToOneThatComesFirst) {
  // a goes without b's grant (b is silent), then b's claim, stamped first, arrives.
  MotionClaims a("a", 1);
  a.Expect({"b"});
  a.SetSilent("b", true);
  a.Claim({Cell(0)});
  ASSERT_EQ(a.TryExecute().verdict, Verdict::kGo);
  MotionClaim first;
  first.ref = {"b", 2, 1};
  first.stamp = 0;
  first.released = false;
  first.boxes = {Cell(0)};
  a.OnClaim(first);
  EXPECT_TRUE(a.Grants().grants.empty());
}

TEST(MotionClaimsTest, LateMessagesOfAReplacedIncarnationAreIgnored) {
  Pair p;
  MotionClaim old_claim = p.b.own();  // b's first incarnation, resting
  MotionGrants old_grants = p.b.Grants();
  old_grants.grants.push_back({"a", 1, 1});  // it had granted a's next claim
  // b restarts and claims; a hears the new incarnation first.
  MotionClaims b2("b", 7);
  b2.Claim({Cell(0)});
  p.a.OnClaim(b2.own());
  p.a.OnGrants(b2.Grants());
  // Then the old incarnation's messages, late: they change nothing.
  p.a.OnClaim(old_claim);
  p.a.OnGrants(old_grants);
  ASSERT_EQ(p.a.claims().count("b"), 1u);
  EXPECT_EQ(p.a.claims().at("b").ref, b2.own().ref);
  EXPECT_TRUE(p.a.Holds(b2.own().ref));
  p.a.Claim({Cell(0)});  // request 1: the old incarnation's grant does not count
  EXPECT_NE(p.a.Decide().verdict, Verdict::kGo);
  // And the old one's loss, noticed late, does not end the new one.
  p.a.OnGone("b", 2);
  EXPECT_TRUE(p.a.Holds(b2.own().ref));
}

TEST(MotionClaimsTest, AnExpectedRobotThatNeverCameCanBeForgotten) {
  MotionClaims a("a", 1);
  a.Expect({"a", "b"});  // itself is never expected
  a.Claim({Cell(0)});
  EXPECT_EQ(a.Decide().waiting_for, std::vector<std::string>{"b"});
  a.Forget("b");
  EXPECT_EQ(a.Decide().verdict, Verdict::kGo);
}

TEST(MotionClaimsTest, ClaimsOverlapWhereAnyTwoOfTheirBoxesMeet) {
  MotionClaim a, b;
  for (int k = 0; k < 200; ++k) {
    a.boxes.push_back(Cell(2 * k));       // even cells
    b.boxes.push_back(Cell(2 * k + 1));   // odd cells, 0.1 apart from the even ones
  }
  EXPECT_FALSE(Overlap(a, b));
  b.boxes.push_back(Eigen::AlignedBox3d(Eigen::Vector3d(150.5, 0.5, 0.5),
                                        Eigen::Vector3d(150.6, 0.6, 0.6)));  // inside cell 150
  EXPECT_TRUE(Overlap(a, b));
  EXPECT_TRUE(Overlap(b, a));
  EXPECT_FALSE(Overlap(a, MotionClaim{}));
}

TEST(MotionClaimsTest, TheRevisionChangesWhenTheGrantsMay) {
  MotionClaims a("a", 1);
  const auto r0 = a.revision();
  MotionClaim theirs;
  theirs.ref = {"b", 2, 1};
  theirs.released = false;
  theirs.boxes = {Cell(0)};
  a.OnClaim(theirs);
  EXPECT_NE(a.revision(), r0);
  const auto r1 = a.revision();
  a.Claim({Cell(0)});
  EXPECT_NE(a.revision(), r1);
}

// ---- Many agents on a bad network ---------------------------------------------------

struct SimOptions {
  int agents = 4;
  int cells = 3;          // claims take 1 or 2 of these: overlaps are frequent
  int ms = 20000;         // simulated milliseconds
  double crash_per_ms = 0;
  double hang_per_ms = 0;      // alive to the others, no progress, for 1 to 5 s
  bool ignore_grants = false;  // the broken rule: move at once (the check must see it)
  std::uint64_t seed = 1;
};

struct SimResult {
  int overlaps = 0;        // ms in which two overlapping motions ran at once
  int executions = 0;
  int timeouts = 0;        // claims withdrawn after waiting 3 s for grants
  int crashes = 0;
  int yields = 0;          // claims withdrawn for one that goes first
  int hangs = 0;
  int late_deliveries = 0;  // messages of a crashed incarnation that arrived after it died
  std::vector<int> per_agent;
};

SimResult Simulate(const SimOptions& o) {
  std::mt19937_64 rng(o.seed);
  const auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  const auto chance = [&](double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; };
  struct Agent {
    std::string id;
    std::uint64_t epoch = 0;
    std::unique_ptr<MotionClaims> claims;
    enum State { kIdle, kClaiming, kMoving, kYielding, kDown } state = kIdle;
    int until = 0;  // ms: end of the motion, of the wait, of the downtime
    int hung_until = 0;
    ClaimRef first;
    MotionGrants published;
  };
  // Per (from, to): the newest message not yet delivered (older ones are lost), and when
  // it arrives. A writer's messages arrive in order; different writers' do not.
  struct InFlight {
    std::optional<MotionClaim> claim;
    std::optional<MotionGrants> grants;
    int claim_at = 0, grants_at = 0;
    std::optional<std::pair<std::uint64_t, int>> gone;  // epoch, when
  };
  const int n = o.agents;
  std::vector<Agent> agents(n);
  std::vector<std::vector<InFlight>> net(n, std::vector<InFlight>(n));
  std::vector<std::string> ids;
  for (int i = 0; i < n; ++i) ids.push_back(fmt::format("r{}", i));
  std::uint64_t next_epoch = 1;
  int now = 0;
  const auto delay = [&] { return chance(0.05) ? uniform(100, 800) : uniform(1, 15); };
  const auto send_claim = [&](int from) {
    for (int to = 0; to < n; ++to) {
      if (to == from) continue;
      InFlight& f = net[from][to];
      f.claim = agents[from].claims->own();
      f.claim_at = std::max(f.claim_at, now + delay());
    }
  };
  // What a crashed incarnation's writers still had on the way: they arrive or not, but
  // nothing replaces them.
  struct Ghost {
    int to = 0;
    InFlight f;
  };
  std::vector<Ghost> ghosts;
  // When the others notice a hung agent's heartbeat stopped, and started again.
  struct Silence {
    int at = 0, observer = 0, agent = 0;
    bool silent = false;
  };
  std::vector<Silence> silences;
  const auto send_grants = [&](int from, bool always = false) {
    Agent& a = agents[from];
    MotionGrants g = a.claims->Grants();
    if (!always && g.grants == a.published.grants) return;
    a.published = g;
    for (int to = 0; to < n; ++to) {
      if (to == from) continue;
      InFlight& f = net[from][to];
      f.grants = g;
      f.grants_at = std::max(f.grants_at, now + delay());
    }
  };
  const auto start = [&](int i) {
    Agent& a = agents[i];
    a.id = ids[i];
    a.epoch = next_epoch++;
    a.claims = std::make_unique<MotionClaims>(a.id, a.epoch);
    a.claims->Expect(ids);
    a.state = Agent::kIdle;
    send_claim(i);  // at start: resting, so that the others know of it
    send_grants(i, true);
    // And it gets what the others last wrote (TRANSIENT_LOCAL).
    for (int from = 0; from < n; ++from) {
      if (from == i || !agents[from].claims || agents[from].state == Agent::kDown) continue;
      InFlight& f = net[from][i];
      f.claim = agents[from].claims->own();
      f.claim_at = std::max(f.claim_at, now + delay());
      f.grants = agents[from].published;
      f.grants_at = std::max(f.grants_at, now + delay());
    }
  };
  // Withdraws or ends agent i's claim and says so; the agent goes on as `next`.
  const auto release = [&](int i, Agent::State next) {
    agents[i].claims->Release();
    agents[i].state = next;
    send_claim(i);
    send_grants(i);
  };
  for (int i = 0; i < n; ++i) start(i);
  SimResult r;
  r.per_agent.assign(n, 0);
  for (now = 1; now <= o.ms; ++now) {
    // Deliveries.
    for (int from = 0; from < n; ++from) {
      for (int to = 0; to < n; ++to) {
        InFlight& f = net[from][to];
        Agent& b = agents[to];
        const bool up = b.state != Agent::kDown;
        if (f.claim && f.claim_at <= now) {
          if (up) b.claims->OnClaim(*f.claim);
          f.claim.reset();
        }
        if (f.grants && f.grants_at <= now) {
          if (up) b.claims->OnGrants(*f.grants);
          f.grants.reset();
        }
        if (f.gone && f.gone->second <= now) {
          if (up) b.claims->OnGone(ids[from], f.gone->first);
          f.gone.reset();
        }
        if (up && now >= b.hung_until) send_grants(to);
      }
    }
    for (auto& q : silences) {
      if (q.at != now || agents[q.observer].state == Agent::kDown) continue;
      agents[q.observer].claims->SetSilent(ids[q.agent], q.silent);
    }
    for (auto& g : ghosts) {
      Agent& b = agents[g.to];
      if (b.state == Agent::kDown) continue;
      if (g.f.claim && g.f.claim_at <= now) {
        ++r.late_deliveries;
        b.claims->OnClaim(*g.f.claim);
        g.f.claim.reset();
        send_grants(g.to);
      }
      if (g.f.grants && g.f.grants_at <= now) {
        ++r.late_deliveries;
        b.claims->OnGrants(*g.f.grants);
        g.f.grants.reset();
      }
    }
    // Each agent's step.
    for (int i = 0; i < n; ++i) {
      Agent& a = agents[i];
      if (a.state != Agent::kDown && o.crash_per_ms > 0 && chance(o.crash_per_ms)) {
        // Its arm stops; its messages in flight may still arrive, then the others notice
        // it is gone (the lease).
        ++r.crashes;
        for (int to = 0; to < n; ++to) {
          if (to == i) continue;
          ghosts.push_back({to, net[i][to]});
          ghosts.back().f.gone.reset();
          net[i][to].claim.reset();
          net[i][to].grants.reset();
          net[i][to].gone = {{a.epoch, now + uniform(200, 1200)}};
        }
        a.state = Agent::kDown;
        a.until = now + uniform(100, 2000);
        continue;
      }
      if (a.state != Agent::kDown && now >= a.hung_until && o.hang_per_ms > 0 &&
          chance(o.hang_per_ms)) {
        ++r.hangs;
        a.hung_until = now + uniform(1000, 5000);
        for (int j = 0; j < n; ++j) {
          if (j == i) continue;
          silences.push_back({now + uniform(300, 1500), j, i, true});
          silences.push_back({a.hung_until + uniform(5, 50), j, i, false});
        }
      }
      if (now < a.hung_until) {
        // Its coordination loop stands still (no grants go out), but a worker waiting for
        // grants still decides as they come, and the world executes what it sent.
        if (a.state == Agent::kClaiming && a.claims->TryExecute().verdict == Verdict::kGo) {
          a.state = Agent::kMoving;
          a.until = now + uniform(20, 300);
          ++r.executions;
          ++r.per_agent[i];
          send_claim(i);
        }
        continue;
      }
      if (now == a.hung_until) send_grants(i, true);
      switch (a.state) {
        case Agent::kDown:
          if (now >= a.until) start(i);
          break;
        case Agent::kIdle:
          if (chance(0.05)) {
            std::vector<Eigen::AlignedBox3d> boxes = {Cell(uniform(0, o.cells - 1))};
            if (chance(0.5)) boxes.push_back(Cell(uniform(0, o.cells - 1)));
            a.claims->Claim(boxes);
            a.state = Agent::kClaiming;
            a.until = now + 3000;
            send_claim(i);
            send_grants(i);
          }
          break;
        case Agent::kClaiming: {
          const auto d = o.ignore_grants ? MotionClaims::Decision{Verdict::kGo, {}, {}}
                                         : a.claims->TryExecute();
          if (d.verdict == Verdict::kGo) {
            a.state = Agent::kMoving;
            a.until = now + uniform(20, 300);
            ++r.executions;
            ++r.per_agent[i];
            send_claim(i);
            send_grants(i);
          } else if (d.verdict == Verdict::kYield) {
            ++r.yields;
            a.first = d.first;
            a.until = now + 10000;
            release(i, Agent::kYielding);
          } else if (now >= a.until) {
            ++r.timeouts;
            release(i, Agent::kIdle);
          }
          break;
        }
        case Agent::kMoving:
          if (now >= a.until) release(i, Agent::kIdle);
          break;
        case Agent::kYielding:
          if (!a.claims->Holds(a.first) || now >= a.until) a.state = Agent::kIdle;
          break;
      }
    }
    // The invariant: no two arms move through the same space at once.
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        // An arm moves until its motion ends, whatever its agent does meanwhile.
        const auto moving = [&](const Agent& a) { return a.state == Agent::kMoving && now < a.until; };
        if (moving(agents[i]) && moving(agents[j]) &&
            Overlap(agents[i].claims->own(), agents[j].claims->own())) {
          ++r.overlaps;
        }
      }
    }
  }
  return r;
}

TEST(MotionClaimsTest, TheInterleavingCheckSeesOverlapsWhenGrantsAreIgnored) {
  SimOptions o;
  o.ignore_grants = true;
  EXPECT_GT(Simulate(o).overlaps, 0);  // so that its zero below means something
}

TEST(MotionClaimsTest, RandomInterleavingsNeverRunTwoOverlappingMotionsAndNeverDeadlock) {
  for (std::uint64_t seed = 1; seed <= kClaimSimSeeds; ++seed) {
    SimOptions o;
    o.seed = seed;
    o.agents = 2 + static_cast<int>(seed % 4);
    const SimResult r = Simulate(o);
    SCOPED_TRACE(fmt::format("seed {}, {} agents", seed, o.agents));
    EXPECT_EQ(r.overlaps, 0);
    EXPECT_GT(r.yields, 0);  // the agents did contend
    // No deadlock: no claim waited 3 s for its grants, and every agent moved often.
    EXPECT_EQ(r.timeouts, 0);
    for (int k : r.per_agent) EXPECT_GE(k, 10);
  }
}

TEST(MotionClaimsTest, AgentsThatHangAreNotWaitedForAndNeverCauseOverlaps) {
  for (std::uint64_t seed = 1; seed <= kClaimSimSeeds; ++seed) {
    SimOptions o;
    o.seed = 200 + seed;
    o.agents = 2 + static_cast<int>(seed % 4);
    o.hang_per_ms = 1.0 / 4000;
    o.ms = 30000;
    const SimResult r = Simulate(o);
    SCOPED_TRACE(fmt::format("seed {}, {} agents, {} hangs, moves per agent {}", o.seed, o.agents,
                             r.hangs, fmt::join(r.per_agent, " ")));
    EXPECT_GT(r.hangs, 0);
    EXPECT_EQ(r.overlaps, 0);
    for (int k : r.per_agent) EXPECT_GE(k, 1);
    EXPECT_GE(r.executions, 5 * o.agents);  // no deadlock: the others went on
  }
}

TEST(MotionClaimsTest, AgentsThatCrashAndRestartNeverCauseOverlapsAndTheOthersGoOn) {
  int late = 0;
  for (std::uint64_t seed = 1; seed <= kClaimSimSeeds; ++seed) {
    SimOptions o;
    o.seed = 100 + seed;
    o.agents = 3 + static_cast<int>(seed % 3);
    o.crash_per_ms = 1.0 / 3000;
    o.ms = 30000;
    const SimResult r = Simulate(o);
    SCOPED_TRACE(fmt::format("seed {}, {} agents, {} crashes", o.seed, o.agents, r.crashes));
    EXPECT_GT(r.crashes, 0);
    EXPECT_EQ(r.overlaps, 0);
    late += r.late_deliveries;
    for (int k : r.per_agent) EXPECT_GE(k, 5);
  }
  EXPECT_GT(late, 0);  // a dead incarnation's messages did arrive late
}

}  // namespace
}  // namespace mrtmp::agents
