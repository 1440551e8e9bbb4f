#include "mrtmp/motion/planner.h"

#include <chrono>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include "mrtmp/common/clock.h"
#include "mrtmp/common/error.h"
#include "mrtmp/common/logging.h"
#include "mrtmp/common/scene_generator.h"

namespace mrtmp::motion {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

using Clock = std::chrono::steady_clock;

// OMPL's messages as our log lines (once per process).
class OmplToSpdlog : public ompl::msg::OutputHandler {
 public:
  void log(const std::string& text, ompl::msg::LogLevel level, const char*, int) override {
    if (level >= ompl::msg::LOG_ERROR) {
      spdlog::error("OMPL: {}", text);
    } else if (level == ompl::msg::LOG_WARN) {
      spdlog::warn("OMPL: {}", text);
    } else {
      spdlog::debug("OMPL: {}", text);
    }
  }
};

void RouteOmplLog() {
  static OmplToSpdlog handler;
  static const bool once = [] {
    ompl::msg::useOutputHandler(&handler);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    return true;
  }();
  (void)once;
}

// Uniform samples from our own seeded generator: plans repeat exactly for a seed.
class SeededSampler : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed)
      : ob::StateSampler(space), rng_(seed) {}
  void sampleUniform(ob::State* state) override {
    const auto* rv = space_->as<ob::RealVectorStateSpace>();
    const auto& b = rv->getBounds();
    auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    for (unsigned i = 0; i < rv->getDimension(); ++i)
      s->values[i] = rng_.Uniform(b.low[i], b.high[i]);
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const auto* rv = space_->as<ob::RealVectorStateSpace>();
    const auto& b = rv->getBounds();
    auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    const auto* n = near->as<ob::RealVectorStateSpace::StateType>();
    for (unsigned i = 0; i < rv->getDimension(); ++i) {
      s->values[i] = std::clamp(rng_.Uniform(n->values[i] - distance, n->values[i] + distance),
                                b.low[i], b.high[i]);
    }
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stddev) override {
    // Box-Muller from the seeded generator.
    const auto* rv = space_->as<ob::RealVectorStateSpace>();
    const auto& b = rv->getBounds();
    auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    const auto* m = mean->as<ob::RealVectorStateSpace::StateType>();
    for (unsigned i = 0; i < rv->getDimension(); ++i) {
      const double u1 = std::max(1e-12, rng_.Uniform()), u2 = rng_.Uniform();
      const double g = std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
      s->values[i] = std::clamp(m->values[i] + stddev * g, b.low[i], b.high[i]);
    }
  }

 private:
  SeededRandom rng_;
};

// Motions checked by our checker at the planner's current step, so that the step can
// shrink when a path fails the dense re-check.
class StepMotionValidator : public ob::MotionValidator {
 public:
  StepMotionValidator(const ob::SpaceInformationPtr& si,
                      const std::function<Eigen::VectorXd(const ob::State*)>& to_q,
                      CollisionChecker* checker, const Eigen::VectorXd* radii,
                      const double* resolution)
      : ob::MotionValidator(si),
        to_q_(to_q),
        checker_(checker),
        radii_(radii),
        resolution_(resolution) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const Eigen::VectorXd a = to_q_(s1), b = to_q_(s2);
    const bool ok = checker_->IsMotionValid(a, b, JointStepFor(*radii_, a, b, *resolution_));
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const Eigen::VectorXd a = to_q_(s1), b = to_q_(s2);
    const int n = StepsFor(a, b, JointStepFor(*radii_, a, b, *resolution_));
    for (int k = 1; k <= n; ++k) {
      if (!checker_->IsStateValid(a + (b - a) * (static_cast<double>(k) / n))) {
        last_valid.second = static_cast<double>(k - 1) / n;
        if (last_valid.first)
          si_->getStateSpace()->interpolate(s1, s2, last_valid.second, last_valid.first);
        ++invalid_;
        return false;
      }
    }
    ++valid_;
    return true;
  }

 private:
  std::function<Eigen::VectorXd(const ob::State*)> to_q_;
  CollisionChecker* checker_;
  const Eigen::VectorXd* radii_;
  const double* resolution_;
};

}  // namespace

const char* PlanStatusName(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSolved:
      return "solved";
    case PlanStatus::kStartInvalid:
      return "start invalid";
    case PlanStatus::kGoalInvalid:
      return "goal invalid";
    case PlanStatus::kGoalUnreachable:
      return "goal unreachable";
    case PlanStatus::kTimedOut:
      return "timed out";
    case PlanStatus::kPathInvalid:
      return "path invalid";
  }
  return "unknown";
}

struct MotionPlanner::Impl {
  std::vector<int> joints;  // entries of q the planner moves
  Eigen::VectorXd fixed;    // the full q of the current request (other entries)
  std::shared_ptr<ob::RealVectorStateSpace> space;
  ob::SpaceInformationPtr si;
  ob::PlannerPtr planner;
  std::uint64_t sampler_seed = 1;
  double resolution = 0.05;  // m between states checked while planning
  Eigen::VectorXd radii;     // the checker's motion radii for the current request

  Eigen::VectorXd ToQ(const ob::State* s) const {
    Eigen::VectorXd q = fixed;
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    for (std::size_t k = 0; k < joints.size(); ++k) q[joints[k]] = v->values[k];
    return q;
  }
  void FromQ(const Eigen::VectorXd& q, ob::State* s) const {
    auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    for (std::size_t k = 0; k < joints.size(); ++k) v->values[k] = q[joints[k]];
  }
};

MotionPlanner::MotionPlanner(std::shared_ptr<const RobotModel> model,
                             std::unique_ptr<CollisionChecker> checker, const std::string& tip_link,
                             PlannerOptions options)
    : model_(std::move(model)),
      checker_(std::move(checker)),
      ik_(model_, tip_link),
      options_(std::move(options)),
      impl_(std::make_unique<Impl>()) {
  RouteOmplLog();
  impl_->joints = ik_.chain_joints();
  const unsigned n = static_cast<unsigned>(impl_->joints.size());
  impl_->space = std::make_shared<ob::RealVectorStateSpace>(n);
  ob::RealVectorBounds bounds(n);
  for (unsigned k = 0; k < n; ++k) {
    bounds.setLow(k, model_->lower()[impl_->joints[k]]);
    bounds.setHigh(k, model_->upper()[impl_->joints[k]]);
  }
  impl_->space->setBounds(bounds);
  Impl* impl = impl_.get();
  impl_->space->setStateSamplerAllocator([impl](const ob::StateSpace* space) {
    return std::make_shared<SeededSampler>(space, impl->sampler_seed);
  });
  impl_->si = std::make_shared<ob::SpaceInformation>(impl_->space);
  CollisionChecker* c = checker_.get();
  impl_->si->setStateValidityChecker(
      [impl, c](const ob::State* s) { return c->IsStateValid(impl->ToQ(s)); });
  impl_->resolution = options_.planning_resolution;
  impl_->radii = checker_->MotionRadii();
  impl_->si->setMotionValidator(std::make_shared<StepMotionValidator>(
      impl_->si, [impl](const ob::State* s) { return impl->ToQ(s); }, c, &impl_->radii,
      &impl_->resolution));
  impl_->si->setup();
  const std::string& name = options_.planner;
  if (name == "rrtconnect") {
    impl_->planner = std::make_shared<og::RRTConnect>(impl_->si);
  } else if (name == "rrt") {
    impl_->planner = std::make_shared<og::RRT>(impl_->si);
  } else if (name == "bitrrt") {
    impl_->planner = std::make_shared<og::BiTRRT>(impl_->si);
  } else if (name == "kpiece1") {
    impl_->planner = std::make_shared<og::KPIECE1>(impl_->si);
  } else if (name != "lean") {
    throw ConfigError("planner options", "planner", name,
                      "expected rrtconnect, rrt, bitrrt, kpiece1 or lean");
  }
}

MotionPlanner::~MotionPlanner() = default;

namespace {

// A point at arc-length fraction `u` along a path, and the segment it lies on.
std::pair<Eigen::VectorXd, std::size_t> PointAt(const std::vector<Eigen::VectorXd>& path,
                                                const std::vector<double>& cumulative, double u) {
  const double target = u * cumulative.back();
  std::size_t i = 0;
  while (i + 2 < cumulative.size() && cumulative[i + 1] < target) ++i;
  const double len = cumulative[i + 1] - cumulative[i];
  const double f = len > 0 ? (target - cumulative[i]) / len : 0;
  return {path[i] + f * (path[i + 1] - path[i]), i};
}

}  // namespace

Check MotionPlanner::CheckStart(const Eigen::VectorXd& start) const {
  if (start.size() != model_->num_q()) {
    return Fails(fmt::format("start has {} values, the robot {}", start.size(), model_->num_q()));
  }
  if (!checker_->IsStateValid(start)) return Fails("start invalid: " + checker_->Explain(start));
  return Ok{};
}

Check MotionPlanner::CheckPath(const std::vector<Eigen::VectorXd>& path) const {
  const Eigen::VectorXd radii = checker_->MotionRadii();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double fine = JointStepFor(radii, path[i], path[i + 1], options_.check_resolution);
    if (checker_->IsMotionValid(path[i], path[i + 1], fine)) continue;
    const auto at = checker_->FirstInvalidState(path[i], path[i + 1], options_.check_resolution);
    return Fails(fmt::format("segment {} of {} fails the re-check at {} m: {}", i, path.size() - 1,
                             options_.check_resolution,
                             at ? checker_->Explain(*at) : std::string("near contact")));
  }
  return Ok{};
}

PlanResult MotionPlanner::Plan(const PlanRequest& request) {
  const auto t0 = Clock::now();
  if (options_.heartbeat) options_.heartbeat();
  PlanResult result;
  CollisionChecker& checker = *checker_;
  const int nq = model_->num_q();
  if (const Check start = CheckStart(request.start); !start) {
    result.status = PlanStatus::kStartInvalid;
    result.detail = start.error();
    result.planning_s = SecondsSince(t0);
    return result;
  }
  const std::uint64_t seed = options_.seed * 0x9e3779b97f4a7c15ull + plans_++;
  Eigen::VectorXd goal;
  if (request.goal) {
    goal = *request.goal;
    if (goal.size() != nq) {
      result.status = PlanStatus::kGoalInvalid;
      result.detail = fmt::format("goal has {} values, the robot {}", goal.size(), nq);
      result.planning_s = SecondsSince(t0);
      return result;
    }
    // The goal moves only the planned joints; the others keep the start's values.
    for (int i = 0; i < nq; ++i) {
      if (std::find(impl_->joints.begin(), impl_->joints.end(), i) == impl_->joints.end())
        goal[i] = request.start[i];
    }
    if (!checker.IsStateValid(goal)) {
      result.status = PlanStatus::kGoalInvalid;
      result.detail = "goal invalid: " + checker.Explain(goal);
      result.planning_s = SecondsSince(t0);
      return result;
    }
  } else if (request.goal_pose) {
    IkOptions ik = options_.ik;
    ik.seed = seed;
    const IkResult r = ik_.Solve(*request.goal_pose, request.start, ik,
                                 [&](const Eigen::VectorXd& q) { return checker.IsStateValid(q); });
    if (r.status != IkStatus::kSolved) {
      result.status = PlanStatus::kGoalUnreachable;
      result.detail = fmt::format("no collision-free IK solution ({}, {} attempts)",
                                  IkStatusName(r.status), r.attempts);
      result.planning_s = SecondsSince(t0);
      return result;
    }
    goal = r.q;
  } else {
    throw std::invalid_argument("PlanRequest: give a goal or a goal_pose");
  }
  result.planning_s = SecondsSince(t0);  // checks and IK so far; searches add to it

  // Search, simplify, re-check densely; should the re-check fail (an obstacle thinner than
  // the planning resolution), again with a finer one, down to the re-check's own. The
  // budget covers planning only (checks, IK, searches).
  impl_->radii = checker.MotionRadii();
  std::optional<std::string> rejected;  // why the last path found failed the re-check
  for (double resolution = options_.planning_resolution;;
       resolution = std::max(options_.check_resolution, resolution / 4)) {
    impl_->resolution = resolution;
    std::vector<Eigen::VectorXd> path;
    const auto t_search = Clock::now();
    if (checker.IsMotionValid(request.start, goal,
                              JointStepFor(impl_->radii, request.start, goal, resolution))) {
      path = {request.start, goal};
      result.direct = true;
    } else if (options_.planner == "lean") {
      result.direct = false;
      const double remaining = std::max(0.0, request.time_budget - result.planning_s);
      path = LeanRrtConnect(request.start, goal, resolution, seed, remaining);
      result.planning_s += SecondsSince(t_search);
      if (path.empty()) {
        result.status = rejected ? PlanStatus::kPathInvalid : PlanStatus::kTimedOut;
        result.detail = rejected ? *rejected + "; no finer path within the budget"
                                 : fmt::format("no path within {:.3f} s", request.time_budget);
        return result;
      }
    } else {
      result.direct = false;
      impl_->fixed = request.start;
      impl_->sampler_seed = seed;
      impl_->planner->clear();
      auto pdef = std::make_shared<ob::ProblemDefinition>(impl_->si);
      ob::ScopedState<> s(impl_->space), g(impl_->space);
      impl_->FromQ(request.start, s.get());
      impl_->FromQ(goal, g.get());
      pdef->setStartAndGoalStates(s, g);
      impl_->planner->setProblemDefinition(pdef);
      if (!impl_->planner->isSetup()) impl_->planner->setup();
      const double remaining = std::max(0.0, request.time_budget - result.planning_s);
      ob::PlannerTerminationCondition ptc = ob::timedPlannerTerminationCondition(remaining);
      if (options_.heartbeat) {
        ptc = ob::plannerOrTerminationCondition(
            ptc, ob::PlannerTerminationCondition([beat = options_.heartbeat] {
              beat();
              return false;
            }));
      }
      const ob::PlannerStatus status = impl_->planner->solve(ptc);
      result.planning_s += SecondsSince(t_search);
      if (status != ob::PlannerStatus::EXACT_SOLUTION) {
        result.status = rejected ? PlanStatus::kPathInvalid : PlanStatus::kTimedOut;
        result.detail = rejected ? *rejected + "; no finer path within the budget"
                                 : fmt::format("no path within {:.3f} s ({})", request.time_budget,
                                               status.asString());
        return result;
      }
      auto* solution = pdef->getSolutionPath()->as<og::PathGeometric>();
      for (const ob::State* st : solution->getStates()) path.push_back(impl_->ToQ(st));
    }
    if (result.direct) result.planning_s += SecondsSince(t_search);

    if (options_.heartbeat) options_.heartbeat();

    const auto t_simplify = Clock::now();
    if (options_.simplify && path.size() > 2) Simplify(path, resolution, seed);
    result.simplify_s += SecondsSince(t_simplify);

    // Every segment again, densely: nothing unchecked is handed out.
    if (options_.heartbeat) options_.heartbeat();
    const auto t_check = Clock::now();
    if (const Check valid = CheckPath(path); !valid) {
      rejected = valid.error();
    } else {
      rejected.reset();
    }
    result.check_s += SecondsSince(t_check);
    if (!rejected) {
      result.status = PlanStatus::kSolved;
      result.path = std::move(path);
      return result;
    }
    if (resolution <= options_.check_resolution || result.planning_s >= request.time_budget) {
      result.status = PlanStatus::kPathInvalid;
      result.detail = fmt::format("{} (planned at {} m)", *rejected, resolution);
      return result;
    }
  }
}

PlanResult MotionPlanner::PlanLinear(const Eigen::VectorXd& start, const Pose& target, double step,
                                     double max_joint_jump) {
  const auto t0 = Clock::now();
  PlanResult result;
  if (const Check valid = CheckStart(start); !valid) {
    result.status = PlanStatus::kStartInvalid;
    result.detail = valid.error();
    return result;
  }
  const Pose from = model_->LinkPose(start, ik_.tip());
  const Eigen::Quaterniond q_from(from.rotation()), q_to(target.rotation());
  const double angle = q_from.angularDistance(q_to);
  const double length = (target.translation() - from.translation()).norm();
  // Steps of at most `step` metres, and of at most about step / 0.1 m rad of turning.
  const int n = std::max(1, static_cast<int>(std::ceil(std::max(length, angle * 0.1) / step)));
  IkOptions ik = options_.ik;
  ik.attempts = 1;  // continuity: only from the previous state
  // Damped least squares from the previous state: it lets the redundant joint drift along
  // the line, where the closed form at a fixed value of it may run into a limit (o7's
  // approach in TmpSimTest.AGraspWhoseFirstArmBranchIsBlockedIsTakenOnAnother fails so).
  ik.closed_form = false;
  std::vector<Eigen::VectorXd> path{start};
  for (int k = 1; k <= n; ++k) {
    const double f = static_cast<double>(k) / n;
    const Pose X = MakePose(from.translation() + f * (target.translation() - from.translation()),
                            q_from.slerp(f, q_to));
    const IkResult r = ik_.Solve(X, path.back(), ik);
    if (r.status != IkStatus::kSolved) {
      result.status = PlanStatus::kGoalUnreachable;
      result.detail = fmt::format("no IK solution {:.3f} m along the line ({})", f * length,
                                  IkStatusName(r.status));
      result.planning_s = SecondsSince(t0);
      return result;
    }
    if ((r.q - path.back()).cwiseAbs().maxCoeff() > max_joint_jump) {
      result.status = PlanStatus::kGoalUnreachable;
      result.detail = fmt::format("the joints would jump {:.3f} rad {:.3f} m along the line",
                                  (r.q - path.back()).cwiseAbs().maxCoeff(), f * length);
      result.planning_s = SecondsSince(t0);
      return result;
    }
    path.push_back(r.q);
  }
  result.planning_s = SecondsSince(t0);
  const auto t1 = Clock::now();
  if (const Check valid = CheckPath(path); !valid) {
    result.status = PlanStatus::kPathInvalid;
    result.detail = "the line is blocked: " + valid.error();
    result.check_s = SecondsSince(t1);
    return result;
  }
  result.check_s = SecondsSince(t1);
  result.status = PlanStatus::kSolved;
  result.path = std::move(path);
  return result;
}

std::vector<Eigen::VectorXd> MotionPlanner::LeanRrtConnect(const Eigen::VectorXd& start,
                                                           const Eigen::VectorXd& goal,
                                                           double resolution, std::uint64_t seed,
                                                           double budget) {
  CollisionChecker& checker = *checker_;
  const std::vector<int>& joints = impl_->joints;
  const int n = static_cast<int>(joints.size());
  const auto deadline = Clock::now() + std::chrono::duration<double>(budget);
  SeededRandom rng(seed);
  // OMPL's default range for RRT-Connect: a fifth of the space's largest extent.
  double extent = 0;
  for (int j : joints) extent += std::pow(model_->upper()[j] - model_->lower()[j], 2);
  const double range = 0.2 * std::sqrt(extent);
  // A tree: the planned joints of each node, flat, and its parent; its nodes also form a
  // k-d tree (built by insertion, the split axis cycling with depth: random samples keep
  // it about balanced) for the nearest-node queries.
  struct Tree {
    int n = 0;
    std::vector<double> x;
    std::vector<int> parent, left, right;
    int size() const { return static_cast<int>(parent.size()); }
    const double* at(int i) const { return &x[static_cast<std::size_t>(i) * n]; }
    void Add(const double* p, int from) {
      const int id = size();
      x.insert(x.end(), p, p + n);
      parent.push_back(from);
      left.push_back(-1);
      right.push_back(-1);
      if (id == 0) return;
      for (int i = 0, depth = 0;; ++depth) {
        const int axis = depth % n;
        int& next = p[axis] < at(i)[axis] ? left[i] : right[i];
        if (next < 0) {
          next = id;
          return;
        }
        i = next;
      }
    }
    int Nearest(const double* p) const {
      int best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      // Depth-first, the near side first; a far side only when the split plane is nearer
      // than the best so far.
      struct Item {
        int node, depth;
        double plane;  // squared distance to the plane that leads here
      };
      Item stack[128];
      int top = 0;
      stack[top++] = {0, 0, 0};
      while (top > 0) {
        const Item it = stack[--top];
        if (it.node < 0 || it.plane >= best_d) continue;
        const double* y = at(it.node);
        double d = 0;
        for (int k = 0; k < n && d < best_d; ++k) d += (p[k] - y[k]) * (p[k] - y[k]);
        if (d < best_d) {
          best_d = d;
          best = it.node;
        }
        const int axis = it.depth % n;
        const double diff = p[axis] - y[axis];
        const int near = diff < 0 ? left[it.node] : right[it.node];
        const int far = diff < 0 ? right[it.node] : left[it.node];
        if (top + 2 > 128) {  // deeper than the stack: the rest is scanned
          for (int i = 0; i < size(); ++i) {
            const double* z = at(i);
            double e = 0;
            for (int k = 0; k < n && e < best_d; ++k) e += (p[k] - z[k]) * (p[k] - z[k]);
            if (e < best_d) {
              best_d = e;
              best = i;
            }
          }
          return best;
        }
        stack[top++] = {far, it.depth + 1, diff * diff};
        stack[top++] = {near, it.depth + 1, 0};
      }
      return best;
    }
  };
  Tree trees[2];
  trees[0].n = trees[1].n = n;
  std::vector<double> a(n), b(n);
  for (int k = 0; k < n; ++k) {
    a[k] = start[joints[k]];
    b[k] = goal[joints[k]];
  }
  trees[0].Add(a.data(), -1);
  trees[1].Add(b.data(), -1);
  Eigen::VectorXd qa = start, qb = start;  // full joint vectors for the checker
  const auto valid = [&](const double* from, const double* to) {
    for (int k = 0; k < n; ++k) {
      qa[joints[k]] = from[k];
      qb[joints[k]] = to[k];
    }
    return checker.IsMotionValid(qa, qb, JointStepFor(impl_->radii, qa, qb, resolution));
  };
  enum class Grow { kTrapped, kAdvanced, kReached };
  std::vector<double> step(n);
  // One step of at most `range` from node `near` of t (its nearest: -1) towards x.
  const auto grow = [&](Tree& t, const double* x, int near = -1) {
    if (near < 0) near = t.Nearest(x);
    const double* from = &t.x[static_cast<std::size_t>(near) * n];
    double d = 0;
    for (int k = 0; k < n; ++k) d += (x[k] - from[k]) * (x[k] - from[k]);
    d = std::sqrt(d);
    const bool reach = d <= range;
    for (int k = 0; k < n; ++k) step[k] = reach ? x[k] : from[k] + (x[k] - from[k]) * (range / d);
    if (!valid(from, step.data())) return Grow::kTrapped;
    t.Add(step.data(), near);
    return reach ? Grow::kReached : Grow::kAdvanced;
  };
  std::vector<double> sample(n), target(n);
  for (long iteration = 0;; ++iteration) {
    if ((iteration & 31) == 0) {
      if (options_.heartbeat) options_.heartbeat();
      if (Clock::now() >= deadline) return {};
    }
    // The smaller tree grows (as VAMP's balanced RRT-Connect does): a tree trapped in a
    // narrow passage gets the samples it needs.
    const int grows = trees[0].size() <= trees[1].size() ? 0 : 1;
    Tree& t = trees[grows];
    Tree& other = trees[grows ^ 1];
    for (int k = 0; k < n; ++k)
      sample[k] = rng.Uniform(model_->lower()[joints[k]], model_->upper()[joints[k]]);
    if (grow(t, sample.data()) == Grow::kTrapped) continue;
    // Connect the other tree to the new node, as far as it goes.
    std::copy_n(&t.x[static_cast<std::size_t>(t.size() - 1) * n], n, target.begin());
    // The first step from the other tree's nearest node, the next ones from the node
    // just added (nearer the target than any other once it advanced).
    Grow g = grow(other, target.data());
    while (g == Grow::kAdvanced) g = grow(other, target.data(), other.size() - 1);
    if (g != Grow::kReached) continue;
    // The two branches, joined: start's tree root first.
    const auto branch = [&](const Tree& tree, int i) {
      std::vector<Eigen::VectorXd> out;
      for (; i >= 0; i = tree.parent[i]) {
        Eigen::VectorXd q = start;
        for (int k = 0; k < n; ++k) q[joints[k]] = tree.x[static_cast<std::size_t>(i) * n + k];
        out.push_back(q);
      }
      return out;
    };
    std::vector<Eigen::VectorXd> from_t = branch(t, t.size() - 1);
    std::vector<Eigen::VectorXd> from_other = branch(other, other.size() - 1);
    // Both end at the same state (the connection): drop one copy.
    from_other.erase(from_other.begin());
    std::vector<Eigen::VectorXd> path;
    const bool t_is_start = grows == 0;
    std::vector<Eigen::VectorXd>& first = t_is_start ? from_t : from_other;
    std::vector<Eigen::VectorXd>& second = t_is_start ? from_other : from_t;
    path.assign(first.rbegin(), first.rend());
    path.insert(path.end(), second.begin(), second.end());
    path.front() = start;
    path.back() = goal;
    return path;
  }
}

void MotionPlanner::Simplify(std::vector<Eigen::VectorXd>& path, double resolution,
                             std::uint64_t seed) {
  CollisionChecker& checker = *checker_;
  SeededRandom rng(seed ^ 0x5bd1e995);
  // Shortcuts between random points of the path, then drop vertices that a straight
  // segment can skip. Deterministic: our own generator.
  for (int miss = 0, tries = 0; miss < 8 && tries < 40 && path.size() > 2; ++tries) {
    std::vector<double> cum{0};
    for (std::size_t i = 0; i + 1 < path.size(); ++i)
      cum.push_back(cum.back() + (path[i + 1] - path[i]).norm());
    double u = rng.Uniform(), v = rng.Uniform();
    if (u > v) std::swap(u, v);
    const auto [a, ia] = PointAt(path, cum, u);
    const auto [b, ib] = PointAt(path, cum, v);
    if (ib <= ia || !checker.IsMotionValid(a, b, JointStepFor(impl_->radii, a, b, resolution))) {
      ++miss;
      continue;
    }
    std::vector<Eigen::VectorXd> shorter(path.begin(), path.begin() + ia + 1);
    shorter.push_back(a);
    shorter.push_back(b);
    shorter.insert(shorter.end(), path.begin() + ib + 1, path.end());
    path = std::move(shorter);
    miss = 0;
  }
  for (std::size_t i = 1; i + 1 < path.size();) {
    if (checker.IsMotionValid(path[i - 1], path[i + 1],
                              JointStepFor(impl_->radii, path[i - 1], path[i + 1], resolution))) {
      path.erase(path.begin() + i);
    } else {
      ++i;
    }
  }
}

}  // namespace mrtmp::motion
