// One motion's course under the claim rule (MotionExecution): the single steps, then many
// agents each carrying out motion after motion with the code the agent runs, over a
// network that delays, drops (all but each writer's newest message) and reorders across
// writers, with a world that executes their commands, and agents that crash and restart:
// never two overlapping motions in the world at once, never a deadlock.
#include "mrtmp/agents/motion_execution.h"

#include <algorithm>
#include <random>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

namespace mrtmp::agents {
namespace {

// Seeds of the randomised simulations: under a sanitizer fewer (still 2 to 5 agents).
constexpr std::uint64_t kExecutionSimSeeds = MRTMP_TEST_SANITIZED ? 4 : 12;

using Phase = MotionExecution::Phase;
using Status = WorldPort::ExecStatus;

Eigen::AlignedBox3d UnitBox(int k) {
  return {Eigen::Vector3d(k, 0, 0), Eigen::Vector3d(k + 0.9, 1, 1)};
}

ArmMotion Motion(double seconds) {
  ArmMotion m;
  m.joint_names = {"j1"};
  m.t = {0, seconds};
  for (double q : {0.0, 1.0}) {
    m.q.push_back(Eigen::VectorXd::Constant(1, q));
    m.qd.push_back(Eigen::VectorXd::Zero(1));
    m.qdd.push_back(Eigen::VectorXd::Zero(1));
  }
  return m;
}

ArmView Arm(std::uint64_t version) {
  ArmView a;
  a.version = version;
  return a;
}

// One agent's side, with the world alive and this arm seen at rest.
struct Agent {
  std::string id;
  MotionClaims claims;
  WorldView view;
  std::map<std::uint64_t, ExecResult> results;
  bool world_alive = true;
  std::uint64_t world_outages = 0;
  std::uint64_t world_version = 7;
  bool world_hears = true;
  bool stopping = false;
  bool valid = true;
  Agent(std::string robot, std::uint64_t epoch)
      : id(robot), claims(robot, epoch), view(std::move(robot)) {
    view.UpdateArm(id, Arm(1));
  }
  MotionExecution::Step Advance(MotionExecution& e, double now) {
    return e.Advance({view, claims, world_alive, world_hears, stopping, world_version, results,
                      [this] { return valid; }, world_outages},
                     now);
  }
};

RobotDescription NoJoints() { return {}; }

// The world's result for `e`'s request, stamped with `version`.
void Answer(Agent& a, const MotionExecution& e, mrtmp::ExecStatus status,
            const std::string& reason, std::uint64_t version = 9) {
  a.results[e.request()] = {"r1", 1, e.request(), status, reason, 1, {}, version};
}

// The motion ended for a new plan, for `reason`, its claim released.
void ExpectReplan(const Agent& a, const MotionExecution::Step& s, const std::string& reason) {
  ASSERT_TRUE(s.outcome);
  EXPECT_EQ(s.outcome->status, Status::kConflict);
  EXPECT_EQ(s.outcome->reason, reason);
  EXPECT_TRUE(a.claims.own().released);
}

// The command sent at 0, then the world's loss noticed: the claim holds at 1 s.
void SentThenLost(Agent& a, MotionExecution& e) {
  ASSERT_TRUE(a.Advance(e, 0.0).command);
  a.world_alive = false;
  a.world_outages = 1;
  EXPECT_FALSE(a.Advance(e, 1.0).outcome);
  EXPECT_FALSE(a.claims.own().released);
}

TEST(MotionExecutionTest, WithoutPeersAMotionIsClaimedSentAndReleasedOnceDone) {
  Agent a("r1", 1);
  const ArmMotion m = Motion(2.0);
  const RobotDescription d = NoJoints();
  MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
  MotionExecution::Step s = a.Advance(e, 0.0);
  EXPECT_TRUE(s.publish_claim);
  EXPECT_TRUE(s.publish_grants);
  ASSERT_TRUE(s.command);
  EXPECT_EQ(s.command->request_id, e.request());
  EXPECT_EQ(s.command->world_version, 7u);
  EXPECT_EQ(s.command->waypoints.size(), 2u);
  EXPECT_EQ(s.activity, AgentActivity::kExecuting);
  EXPECT_EQ(e.phase(), Phase::kExecuting);
  EXPECT_TRUE(a.claims.own().executing);

  EXPECT_TRUE(a.Advance(e, 1.0).Idle());  // the world has not answered
  a.results[e.request() + 1] = {};        // another command's result is not this one's
  EXPECT_TRUE(a.Advance(e, 1.0).Idle());
  a.results[e.request()] = {"r1", 1, e.request(), mrtmp::ExecStatus::kDone, "", 2.1, {}, 9};
  s = a.Advance(e, 2.5);
  ASSERT_TRUE(s.outcome);
  EXPECT_EQ(s.outcome->status, Status::kDone);
  EXPECT_DOUBLE_EQ(s.outcome->sim_seconds, 2.1);
  EXPECT_EQ(s.activity, AgentActivity::kPlanning);
  EXPECT_TRUE(s.publish_claim);
  EXPECT_TRUE(a.claims.own().released);
  EXPECT_EQ(a.results.count(e.request()), 0u);
  EXPECT_EQ(e.phase(), Phase::kDone);
  EXPECT_TRUE(a.Advance(e, 3.0).Idle());
}

TEST(MotionExecutionTest, AClaimCarriesAtMostTheMessagesBoxesAndHoldsAllTheSweptOnes) {
  Agent a("r1", 1);
  const ArmMotion m = Motion(2.0);
  const RobotDescription d = NoJoints();
  std::vector<Eigen::AlignedBox3d> swept;
  for (int k = 0; k < 3000; ++k) swept.push_back(UnitBox(k));
  MotionExecution e(m, swept, d, "r1", 1, {}, 0.0);
  ASSERT_TRUE(a.Advance(e, 0.0).command);
  const auto& boxes = a.claims.own().boxes;
  EXPECT_LE(boxes.size(), MotionClaim::kMaxBoxes);
  EXPECT_GT(boxes.size(), MotionClaim::kMaxBoxes / 2);
  for (const auto& b : swept) {
    EXPECT_TRUE(std::any_of(boxes.begin(), boxes.end(), [&](const auto& c) {
      return c.contains(b);
    })) << "a swept box is outside the claim";
  }
}

TEST(MotionExecutionTest, WithoutEveryGrantTheClaimIsWithdrawnAfterTheTimeout) {
  Agent a("r1", 1);
  a.claims.Expect({"r2"});
  const ArmMotion m = Motion(1.0);
  const RobotDescription d = NoJoints();
  MotionExecution::Options o;
  o.grant_timeout = 5;
  MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, o, 0.0);
  EXPECT_FALSE(a.Advance(e, 0.0).command);
  EXPECT_EQ(e.phase(), Phase::kAwaitGrants);
  EXPECT_TRUE(a.Advance(e, 4.9).Idle());
  const auto s = a.Advance(e, 5.0);
  ASSERT_TRUE(s.outcome);
  EXPECT_EQ(s.outcome->status, Status::kConflict);
  EXPECT_EQ(s.outcome->reason, "no grant within 5 s from r2");
  EXPECT_TRUE(a.claims.own().released);
}

TEST(MotionExecutionTest, AClaimThatComesFirstIsWaitedForUntilItsArmIsSeenAtRest) {
  Agent a("r1", 1), b("r2", 2);
  a.claims.Expect({"r2"});
  b.claims.Expect({"r1"});
  b.claims.Claim({UnitBox(0)});  // first: stamped before r1's
  a.claims.OnClaim(b.claims.own());
  const ArmMotion m = Motion(1.0);
  const RobotDescription d = NoJoints();
  MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
  auto s = a.Advance(e, 0.0);
  EXPECT_FALSE(s.outcome);
  EXPECT_EQ(e.phase(), Phase::kYielding);
  EXPECT_NE(s.note.find("r2's motion holds the space"), std::string::npos) << s.note;
  EXPECT_TRUE(a.claims.own().released);
  EXPECT_TRUE(a.Advance(e, 10.0).Idle());
  // r2 moves and releases at arm version 5; r1 goes on once it sees r2's arm there.
  b.claims.Release(5);
  a.claims.OnClaim(b.claims.own());
  EXPECT_TRUE(a.Advance(e, 11.0).Idle());
  EXPECT_EQ(e.phase(), Phase::kAwaitRest);
  a.view.UpdateArm("r2", Arm(4));
  EXPECT_TRUE(a.Advance(e, 11.1).Idle());
  a.view.UpdateArm("r2", Arm(5));
  s = a.Advance(e, 11.2);
  ASSERT_TRUE(s.outcome);
  EXPECT_EQ(s.outcome->status, Status::kConflict);
  EXPECT_EQ(s.outcome->reason, "waited for r2");
}

TEST(MotionExecutionTest, AWorldGoneBeforeTheClaimIsWaitedForThenGivenUp) {
  Agent a("r1", 1);
  a.world_alive = false;
  const ArmMotion m = Motion(1.0);
  const RobotDescription d = NoJoints();
  MotionExecution::Options o;
  o.world_wait = 30;
  MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, o, 0.0);
  EXPECT_TRUE(a.Advance(e, 29.0).Idle());
  EXPECT_EQ(e.request(), 0u);  // nothing claimed while the world is gone
  auto s = a.Advance(e, 30.0);
  ASSERT_TRUE(s.outcome);
  EXPECT_EQ(s.outcome->status, Status::kConflict);
  EXPECT_EQ(s.outcome->reason, "the world is gone");

  MotionExecution stopped(m, {UnitBox(0)}, d, "r1", 1, o, 0.0);
  a.stopping = true;
  s = a.Advance(stopped, 1.0);
  ASSERT_TRUE(s.outcome);
  EXPECT_EQ(s.outcome->status, Status::kStopped);
}

// A command the world's reader is not there for yet would be lost: nothing is claimed
// until the world hears this agent.
TEST(MotionExecutionTest, NothingIsClaimedBeforeTheWorldHearsTheCommands) {
  Agent a("r1", 1);
  a.world_hears = false;
  const ArmMotion m = Motion(1.0);
  const RobotDescription d = NoJoints();
  MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
  EXPECT_TRUE(a.Advance(e, 1.0).Idle());
  EXPECT_EQ(e.request(), 0u);
  a.world_hears = true;
  EXPECT_TRUE(a.Advance(e, 1.1).command);

  MotionExecution never(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
  a.world_hears = false;
  const auto s = a.Advance(never, 30.0);
  ASSERT_TRUE(s.outcome);
  EXPECT_EQ(s.outcome->status, Status::kConflict);
  EXPECT_EQ(s.outcome->reason, "the world does not hear this agent's commands");
}

TEST(MotionExecutionTest, APlanNoLongerValidOnceGrantedIsGivenUp) {
  Agent a("r1", 1);
  a.valid = false;
  const ArmMotion m = Motion(1.0);
  const RobotDescription d = NoJoints();
  MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
  const auto s = a.Advance(e, 0.0);
  ASSERT_TRUE(s.outcome);
  EXPECT_FALSE(s.command);
  EXPECT_EQ(s.outcome->status, Status::kConflict);
  EXPECT_EQ(s.outcome->reason, "another arm moved into the plan");
  EXPECT_TRUE(a.claims.own().released);
}

TEST(MotionExecutionTest, DuringTheMotionTheClaimHoldsUntilTheWorldAnswersOrGoes) {
  const ArmMotion m = Motion(2.0);
  const RobotDescription d = NoJoints();
  {
    Agent a("r1", 1);
    MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
    ASSERT_TRUE(a.Advance(e, 0.0).command);
    a.results[e.request()] = {"r1", 1, e.request(), mrtmp::ExecStatus::kAborted, "contact", 1, {}, 9};
    const auto s = a.Advance(e, 1.0);
    ASSERT_TRUE(s.outcome);
    EXPECT_EQ(s.outcome->status, Status::kFailed);
    EXPECT_EQ(s.outcome->reason, "contact");
  }
  {
    // Gone: the claim holds while no world speaks (the next may have the command), up to
    // the world wait.
    Agent a("r1", 1);
    MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
    SentThenLost(a, e);
    EXPECT_FALSE(a.Advance(e, 30.0).outcome);
    ExpectReplan(a, a.Advance(e, 31.5), "the world went away during the motion");
  }
  {
    // Lost and back, the same world (a partition, or a late loss of the world before the
    // restarted one): it has the command, and its result ends the motion.
    Agent a("r1", 1);
    MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
    SentThenLost(a, e);
    a.world_alive = true;
    a.world_version += 4;
    EXPECT_FALSE(a.Advance(e, 2.0).outcome);
    EXPECT_FALSE(a.claims.own().released);
    Answer(a, e, mrtmp::ExecStatus::kAborted, "contact");
    const auto s = a.Advance(e, 2.5);
    ASSERT_TRUE(s.outcome);
    EXPECT_EQ(s.outcome->reason, "contact");
  }
  {
    // Back as a restarted world (its versions a multiple of 2^32 higher): it knows nothing
    // of a command made against its predecessor.
    Agent a("r1", 1);
    MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
    SentThenLost(a, e);
    a.world_alive = true;
    a.world_version = (std::uint64_t{1} << 32) + 1;
    ExpectReplan(a, a.Advance(e, 2.0), "the world went away during the motion");
  }
  {
    // The restarted world's refusal of a command made against its predecessor comes before
    // its status: the world restarted, so plan again (not a failed task).
    Agent a("r1", 1);
    MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
    ASSERT_TRUE(a.Advance(e, 0.0).command);
    Answer(a, e, mrtmp::ExecStatus::kRejected, "sent to an earlier world",
           (std::uint64_t{1} << 32) + 2);
    ExpectReplan(a, a.Advance(e, 0.5), "the world restarted during the motion");
  }
  {
    // Restarted before its loss was noticed: alive, but it knows nothing of the command.
    Agent a("r1", 1);
    MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
    ASSERT_TRUE(a.Advance(e, 0.0).command);
    EXPECT_FALSE(a.Advance(e, 0.5).outcome);
    a.world_outages = 1;
    a.world_version = (std::uint64_t{1} << 32) + 3;  // its status
    const auto s = a.Advance(e, 1.0);
    ASSERT_TRUE(s.outcome);
    EXPECT_EQ(s.outcome->status, Status::kConflict);
    EXPECT_EQ(s.outcome->reason, "the world went away during the motion");
  }
  {
    // Made against the restarted world, whose states came before its status: that world
    // has the command, and the claim holds until its result.
    Agent a("r1", 1);
    a.world_version = (std::uint64_t{1} << 32) + 3;
    MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
    ASSERT_TRUE(a.Advance(e, 0.0).command);
    a.world_outages = 1;
    a.world_version += 2;
    const auto waiting = a.Advance(e, 1.0);
    EXPECT_FALSE(waiting.outcome) << waiting.outcome->reason;
    EXPECT_FALSE(a.claims.own().released);
    Answer(a, e, mrtmp::ExecStatus::kAborted, "contact");
    const auto s = a.Advance(e, 1.5);
    ASSERT_TRUE(s.outcome);
    EXPECT_EQ(s.outcome->reason, "contact");
  }
  {
    Agent a("r1", 1);
    MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
    ASSERT_TRUE(a.Advance(e, 0.0).command);
    e.CommandNotSent();
    const auto s = a.Advance(e, 0.1);
    ASSERT_TRUE(s.outcome);
    EXPECT_EQ(s.outcome->status, Status::kFailed);
    EXPECT_EQ(s.outcome->reason, "could not publish the command");
    EXPECT_EQ(s.activity, AgentActivity::kPlanning);
  }
  {
    // Overdue by the world's clock, not the wall's: 2 s of motion plus 30 s.
    Agent a("r1", 1);
    MotionExecution e(m, {UnitBox(0)}, d, "r1", 1, {}, 0.0);
    ASSERT_TRUE(a.Advance(e, 0.0).command);
    a.view.set_sim_time(32.0);
    EXPECT_TRUE(a.Advance(e, 500.0).Idle());
    a.view.set_sim_time(32.5);
    const auto s = a.Advance(e, 500.0);
    ASSERT_TRUE(s.outcome);
    EXPECT_EQ(s.outcome->status, Status::kFailed);
    EXPECT_NE(s.outcome->reason.find("no result from the world within 32 simulated s"),
              std::string::npos)
        << s.outcome->reason;
  }
}

// Many agents, one world, milliseconds of simulated time.
struct ExecSimOptions {
  int agents = 4;
  int cells = 3;  // claims take 1 or 2 of these: overlaps are frequent
  int ms = 20000;
  double crash_per_ms = 0;
  bool deaf = false;  // the agents hear nothing of each other (the check must see it)
  std::uint64_t seed = 1;
};

struct ExecSimResult {
  int overlaps = 0;  // ms in which two overlapping motions ran in the world at once
  int crashes = 0;
  int timeouts = 0;  // claims withdrawn without every grant
  int yields = 0;
  std::vector<int> done;  // motions done, per agent
};

ExecSimResult SimulateExecution(const ExecSimOptions& o) {
  std::mt19937_64 rng(o.seed);
  const auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  const auto chance = [&](double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; };
  const int n = o.agents;
  std::vector<std::string> ids;
  for (int i = 0; i < n; ++i) ids.push_back(fmt::format("r{}", i));
  const RobotDescription description = NoJoints();
  MotionExecution::Options options;
  options.grant_timeout = 3.0;
  options.rest_wait = 3.0;

  // The world: each arm's motion runs from the command's arrival for its duration; its
  // result and its arm's states (a version per millisecond) reach the agents later.
  struct WorldMotion {
    std::uint64_t epoch = 0, request = 0;
    int start = 0, end = 0;
    std::vector<Eigen::AlignedBox3d> boxes;
  };
  std::vector<std::optional<WorldMotion>> moving(n);
  struct Command {
    int at = 0;
    WorldMotion motion;
  };
  std::vector<std::vector<Command>> commands(n);
  struct Result {
    int at = 0;
    std::uint64_t epoch = 0;
    ExecResult result;
  };
  std::vector<std::vector<Result>> results(n);

  struct Node {
    std::uint64_t epoch = 0;
    std::unique_ptr<Agent> agent;
    std::unique_ptr<ArmMotion> motion;
    std::unique_ptr<MotionExecution> exec;
    std::vector<Eigen::AlignedBox3d> boxes;  // what the motion sweeps
    bool down = false;
    int until = 0;  // ms: end of the downtime
    MotionGrants published;
  };
  std::vector<Node> nodes(n);
  struct InFlight {  // per (from, to): the newest message not yet delivered
    std::optional<MotionClaim> claim;
    std::optional<MotionGrants> grants;
    int claim_at = 0, grants_at = 0;
    std::optional<std::pair<std::uint64_t, int>> gone;
  };
  std::vector<std::vector<InFlight>> net(n, std::vector<InFlight>(n));
  std::vector<std::optional<int>> world_notices_gone(n);
  std::uint64_t next_epoch = 1;
  int now = 0;
  const auto delay = [&] { return chance(0.05) ? uniform(100, 800) : uniform(1, 15); };
  const auto send_claim = [&](int from) {
    if (o.deaf) return;
    for (int to = 0; to < n; ++to) {
      if (to == from) continue;
      net[from][to].claim = nodes[from].agent->claims.own();
      net[from][to].claim_at = std::max(net[from][to].claim_at, now + delay());
    }
  };
  const auto send_grants = [&](int from, bool always = false) {
    if (o.deaf) return;
    Node& a = nodes[from];
    MotionGrants g = a.agent->claims.Grants();
    if (!always && g.grants == a.published.grants) return;
    a.published = g;
    for (int to = 0; to < n; ++to) {
      if (to == from) continue;
      net[from][to].grants = g;
      net[from][to].grants_at = std::max(net[from][to].grants_at, now + delay());
    }
  };
  const auto start = [&](int i) {
    Node& a = nodes[i];
    a.epoch = next_epoch++;
    a.agent = std::make_unique<Agent>(ids[i], a.epoch);
    if (!o.deaf) a.agent->claims.Expect(ids);
    a.exec.reset();
    a.down = false;
    send_claim(i);
    send_grants(i, true);
    for (int from = 0; from < n; ++from) {  // what the others last wrote (TRANSIENT_LOCAL)
      if (o.deaf || from == i || nodes[from].down || !nodes[from].agent) continue;
      net[from][i].claim = nodes[from].agent->claims.own();
      net[from][i].claim_at = std::max(net[from][i].claim_at, now + delay());
      net[from][i].grants = nodes[from].published;
      net[from][i].grants_at = std::max(net[from][i].grants_at, now + delay());
    }
  };
  for (int i = 0; i < n; ++i) start(i);
  ExecSimResult r;
  r.done.assign(n, 0);
  for (now = 1; now <= o.ms; ++now) {
    const double t = now / 1000.0;
    // The world.
    for (int i = 0; i < n; ++i) {
      if (moving[i] && now >= moving[i]->end) {
        results[i].push_back({now + delay(), moving[i]->epoch,
                              {ids[i], moving[i]->epoch, moving[i]->request,
                               mrtmp::ExecStatus::kDone, "", 0.1, {}, 0}});
        moving[i].reset();
      }
      if (world_notices_gone[i] && *world_notices_gone[i] == now) {
        moving[i].reset();  // the arm of an agent that is gone stops where it is
        world_notices_gone[i].reset();
      }
      for (auto c = commands[i].begin(); c != commands[i].end();) {
        if (c->at > now) {
          ++c;
          continue;
        }
        if (!moving[i] && !nodes[i].down && c->motion.epoch == nodes[i].epoch) {
          const int duration = c->motion.end - c->motion.start;
          c->motion.start = now;
          c->motion.end = now + duration;
          moving[i] = c->motion;
        }
        c = commands[i].erase(c);
      }
    }
    // Arm states and results, deliveries.
    for (int to = 0; to < n; ++to) {
      Node& b = nodes[to];
      if (b.down) continue;
      if (now % 10 == 0) {
        for (int i = 0; i < n; ++i) {
          if (!moving[i]) b.agent->view.UpdateArm(ids[i], Arm(now));
        }
      }
      for (auto res = results[to].begin(); res != results[to].end();) {
        if (res->at > now) {
          ++res;
          continue;
        }
        if (res->epoch == b.epoch) b.agent->results[res->result.request_id] = res->result;
        res = results[to].erase(res);
      }
      for (int from = 0; from < n; ++from) {
        InFlight& f = net[from][to];
        if (f.claim && f.claim_at <= now) {
          b.agent->claims.OnClaim(*f.claim);
          f.claim.reset();
        }
        if (f.grants && f.grants_at <= now) {
          b.agent->claims.OnGrants(*f.grants);
          f.grants.reset();
        }
        if (f.gone && f.gone->second <= now) {
          b.agent->claims.OnGone(ids[from], f.gone->first);
          f.gone.reset();
        }
      }
      send_grants(to);  // the coordination loop, every millisecond
    }
    // The agents' workers.
    for (int i = 0; i < n; ++i) {
      Node& a = nodes[i];
      if (a.down) {
        if (now >= a.until) start(i);
        continue;
      }
      if (o.crash_per_ms > 0 && chance(o.crash_per_ms)) {
        ++r.crashes;
        a.down = true;
        a.until = now + uniform(100, 2000);
        // The world notices first (its lease), the others after; what was on the way from
        // the dead incarnation is lost.
        world_notices_gone[i] = now + uniform(200, 400);
        for (int to = 0; to < n; ++to) {
          if (to == i) continue;
          net[i][to].claim.reset();
          net[i][to].grants.reset();
          net[i][to].gone = {{a.epoch, now + uniform(500, 1200)}};
        }
        continue;
      }
      if (!a.exec && chance(0.05)) {
        std::vector<Eigen::AlignedBox3d> boxes = {UnitBox(uniform(0, o.cells - 1))};
        if (chance(0.5)) boxes.push_back(UnitBox(uniform(0, o.cells - 1)));
        a.boxes = boxes;
        a.motion = std::make_unique<ArmMotion>(Motion(uniform(20, 300) / 1000.0));
        a.exec = std::make_unique<MotionExecution>(*a.motion, boxes, description, ids[i], a.epoch,
                                                   options, t);
      }
      if (!a.exec) continue;
      const MotionExecution::Step s = a.agent->Advance(*a.exec, t);
      if (s.publish_claim) send_claim(i);
      if (s.publish_grants) send_grants(i);
      if (s.command) {
        WorldMotion w{a.epoch, s.command->request_id, 0,
                      static_cast<int>(std::lround(a.motion->duration() * 1000)), a.boxes};
        commands[i].push_back({now + delay(), w});
      }
      if (!s.note.empty()) ++r.yields;
      if (s.outcome) {
        if (s.outcome->status == Status::kDone) ++r.done[i];
        if (s.outcome->reason.rfind("no grant", 0) == 0) ++r.timeouts;
        a.exec.reset();
      }
    }
    // The invariant: no two arms move through the same space at once.
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if (!moving[i] || !moving[j]) continue;
        MotionClaim a, b;
        a.boxes = moving[i]->boxes;
        b.boxes = moving[j]->boxes;
        if (Overlap(a, b)) ++r.overlaps;
      }
    }
  }
  return r;
}

TEST(MotionExecutionTest, TheInterleavingCheckSeesOverlapsOfAgentsThatHearNothing) {
  ExecSimOptions o;
  o.deaf = true;
  EXPECT_GT(SimulateExecution(o).overlaps, 0);  // so that its zero below means something
}

TEST(MotionExecutionTest, RandomInterleavingsNeverRunTwoOverlappingMotionsAndNeverDeadlock) {
  for (std::uint64_t seed = 1; seed <= kExecutionSimSeeds; ++seed) {
    ExecSimOptions o;
    o.seed = 300 + seed;
    o.agents = 2 + static_cast<int>(seed % 4);
    o.ms = 30000;
    const ExecSimResult r = SimulateExecution(o);
    SCOPED_TRACE(fmt::format("seed {}, {} agents, done per agent {}", o.seed, o.agents,
                             fmt::join(r.done, " ")));
    EXPECT_EQ(r.overlaps, 0);
    EXPECT_GT(r.yields, 0);  // the agents did contend
    // No deadlock: no claim waited 3 s for its grants, and every agent moved often (five
    // agents share three cells: some wait long behind the others).
    EXPECT_EQ(r.timeouts, 0);
    for (int k : r.done) EXPECT_GE(k, 5);
  }
}

TEST(MotionExecutionTest, AgentsThatCrashAndRestartNeverCauseOverlapsAndTheOthersGoOn) {
  for (std::uint64_t seed = 1; seed <= kExecutionSimSeeds; ++seed) {
    ExecSimOptions o;
    o.seed = 400 + seed;
    o.agents = 3 + static_cast<int>(seed % 3);
    o.crash_per_ms = 1.0 / 3000;
    o.ms = 30000;
    const ExecSimResult r = SimulateExecution(o);
    SCOPED_TRACE(fmt::format("seed {}, {} agents, {} crashes, done per agent {}", o.seed,
                             o.agents, r.crashes, fmt::join(r.done, " ")));
    EXPECT_GT(r.crashes, 0);
    EXPECT_EQ(r.overlaps, 0);
    for (int k : r.done) EXPECT_GE(k, 5);
  }
}

}  // namespace
}  // namespace mrtmp::agents
