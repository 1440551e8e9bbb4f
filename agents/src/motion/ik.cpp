#include "mrtmp/motion/ik.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "mrtmp/common/scene_generator.h"

namespace mrtmp::motion {

namespace {
// An attempt whose error has not fallen by 0.1 % in 15 iterations is given up: damped least
// squares that stalls this long sits in a local minimum (a pose this branch cannot take),
// and the iterations left would be spent there.
constexpr double kStallShare = 0.001;
constexpr int kStallIterations = 15;
// ... unless it is already this many position tolerances close (a slow last approach).
constexpr double kStallFar = 100;
// Near misses of the closed form (solutions just past a joint limit) polished by damped
// least squares when the sweep gives nothing accepted.
constexpr int kPolishedMisses = 3;
}  // namespace

const char* IkStatusName(IkStatus status) {
  switch (status) {
    case IkStatus::kSolved:
      return "solved";
    case IkStatus::kOutOfReach:
      return "out of reach";
    case IkStatus::kNoSolution:
      return "no solution";
  }
  return "unknown";
}

IkSolver::IkSolver(std::shared_ptr<const RobotModel> model, const std::string& tip_link)
    : model_(std::move(model)), tip_(model_->LinkIndex(tip_link)) {
  if (tip_ < 0) throw std::invalid_argument("IkSolver: no link " + tip_link);
  for (int link : model_->Chain(tip_)) {
    const int j = model_->links()[link].joint;
    if (j < 0) continue;
    const ModelJoint& joint = model_->joints()[j];
    // A mimic joint on the chain moves with its driver's entry: one column, once.
    if (joint.q_index >= 0 &&
        std::find(joints_.begin(), joints_.end(), joint.q_index) == joints_.end()) {
      if (first_joint_ < 0) first_joint_ = j;
      joints_.push_back(joint.q_index);
    }
    if (first_joint_ >= 0 && j != first_joint_) reach_ += joint.X_PJ.translation().norm();
  }
  if (joints_.empty()) throw std::invalid_argument("IkSolver: no moving joint up to " + tip_link);
  if (auto closed = SevenJointIk::ForChain(model_, tip_)) {
    closed_form_ = std::make_shared<const SevenJointIk>(std::move(*closed));
  }
  // Fixed offsets of moving joints along their axes (prismatic travel) add to the reach.
  for (int qi : joints_) {
    const auto& d = model_->description().joints[qi];
    if (d.type == ActuatedJoint::Type::kPrismatic)
      reach_ += std::max(std::abs(d.lower), std::abs(d.upper));
  }
}

bool IkSolver::WithinReach(const Pose& X_BT, const Eigen::VectorXd& seed) const {
  // The first moving joint's origin does not move with the chain's own coordinates.
  const int base_link = model_->joints()[first_joint_].parent_link;
  const Eigen::Vector3d shoulder =
      (model_->LinkPose(seed, base_link) * model_->joints()[first_joint_].X_PJ).translation();
  return (X_BT.translation() - shoulder).norm() <= reach_;
}

int IkSolver::ClosedFormCandidates(const Pose& X_BT, const Eigen::VectorXd& seed, int free_samples,
                                   bool seed_value,
                                   const std::function<bool(const Eigen::VectorXd&)>& visit,
                                   std::vector<SevenJointIk::NearMiss>* near) const {
  const int last = joints_.back();
  const double lo = model_->lower()[last], hi = model_->upper()[last];
  const double q0 = std::clamp(seed[last], lo, hi);
  const double step = (hi - lo) / std::max(1, free_samples);
  const int farthest = free_samples > 0 ? free_samples : 0;
  const auto distance = [&](const Eigen::VectorXd& q) {
    double d = 0;
    for (int qi : joints_) d += (q[qi] - seed[qi]) * (q[qi] - seed[qi]);
    return d;
  };
  std::vector<Eigen::VectorXd> at;
  int looked = 0;
  const auto at_value = [&](double value) {
    ++looked;
    at.clear();
    closed_form_->Solve(X_BT, value, seed, at, near);
    std::sort(at.begin(), at.end(), [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
      return distance(a) < distance(b);
    });
    return std::all_of(at.begin(), at.end(), visit);
  };
  // The seed's value, then outwards on both sides in steps until both ends are passed,
  // then the ends themselves: poses near the free joint's limit are often reached only
  // there.
  for (int k = seed_value ? 0 : 1; k <= farthest; ++k) {
    bool inside = false;
    for (const double side : {1.0, -1.0}) {
      if (k == 0 && side < 0) continue;
      const double value = q0 + side * k * step;
      if (value < lo || value > hi) continue;
      inside = true;
      if (!at_value(value)) return looked;
    }
    if (!inside) break;
  }
  if (farthest > 0) {
    for (const double end : {hi, lo}) {
      if (std::abs(end - q0) > 1e-9 && !at_value(end)) return looked;
    }
  }
  return looked;
}

IkResult IkSolver::Solve(const Pose& X_BT, const Eigen::VectorXd& seed, const IkOptions& options,
                         const std::function<bool(const Eigen::VectorXd&)>& accept) const {
  IkResult best;
  best.q = seed;
  best.position_error = best.orientation_error = std::numeric_limits<double>::infinity();
  if (!WithinReach(X_BT, seed)) {
    best.status = IkStatus::kOutOfReach;
    return best;
  }
  if (options.closed_form && closed_form_) {
    // The seed's own basin first, by damped least squares from it: a seed next to a
    // solution (the previous step of a straight move, a grasp for its pre-grasp) gets
    // that one, as without the closed form. Then, instead of random restarts, every
    // exact solution of the sweep, those nearest the seed first.
    IkOptions from_seed = options;
    from_seed.closed_form = false;
    from_seed.attempts = 1;
    IkResult own = Solve(X_BT, seed, from_seed, accept);
    if (own.status == IkStatus::kSolved) return own;
    best.attempts = own.attempts;
    best.iterations = own.iterations;
    best.q = own.q;
    best.position_error = own.position_error;
    best.orientation_error = own.orientation_error;
    if (options.free_samples <= 0) return best;
    best.attempts +=
        ClosedFormCandidates(X_BT, seed, options.free_samples, true, [&](const Eigen::VectorXd& q) {
          ++best.iterations;
          // An exact solution that is refused is still the best attempt there is.
          best.q = q;
          best.position_error = best.orientation_error = 0;
          if (accept && !accept(q)) return true;
          best.status = IkStatus::kSolved;
          return false;
        });
    return best;
  }
  const int n = static_cast<int>(joints_.size());
  const Eigen::VectorXd& lo = model_->lower();
  const Eigen::VectorXd& hi = model_->upper();
  SeededRandom rng(options.seed);
  for (int attempt = 0; attempt < options.attempts; ++attempt) {
    // Only the chain's entries are ours: the others keep the seed's values.
    Eigen::VectorXd q = seed;
    for (int qi : joints_)
      q[qi] = attempt == 0 ? std::clamp(seed[qi], lo[qi], hi[qi]) : rng.Uniform(lo[qi], hi[qi]);
    ++best.attempts;
    double lambda = 0.05;
    double last_error = std::numeric_limits<double>::infinity();
    // Where the attempt stalls (the pose beyond the arm's reach in this branch): the best
    // error of the attempt and when it last fell by a meaningful share.
    double attempt_best = std::numeric_limits<double>::infinity();
    int improved_at = 0;
    for (int it = 0; it < options.max_iterations; ++it) {
      ++best.iterations;
      // One walk down the chain gives the tip's pose and the Jacobian.
      Pose X;
      const auto J_full = model_->Jacobian(q, tip_, Eigen::Vector3d::Zero(), &X);
      const Eigen::Vector3d ep = X_BT.translation() - X.translation();
      const Eigen::AngleAxisd aa(X_BT.rotation() * X.rotation().transpose());
      const Eigen::Vector3d er = aa.angle() * aa.axis();
      const double pe = ep.norm(), re = er.norm();
      // One error measure: metres plus 0.1 m per radian.
      const double error = pe + 0.1 * re;
      if (error < best.position_error + 0.1 * best.orientation_error) {
        best.q = q;
        best.position_error = pe;
        best.orientation_error = re;
      }
      if (pe < options.position_tolerance && re < options.orientation_tolerance) {
        if (!accept || accept(q)) {
          best.status = IkStatus::kSolved;
          best.q = q;
          best.position_error = pe;
          best.orientation_error = re;
          return best;
        }
        break;  // refused: try another attempt
      }
      if (error < attempt_best * (1 - kStallShare)) {
        attempt_best = error;
        improved_at = it;
      } else if (it - improved_at >= kStallIterations &&
                 attempt_best > kStallFar * options.position_tolerance) {
        break;  // stalled far from the pose: another attempt
      }
      // Damped least squares, with more damping when the error grew.
      lambda = error < last_error ? std::max(1e-4, lambda * 0.7) : std::min(1.0, lambda * 2);
      last_error = error;
      Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, n);
      for (int k = 0; k < n; ++k) J.col(k) = J_full.col(joints_[k]);
      Eigen::Matrix<double, 6, 1> e;
      e << er, ep;
      const Eigen::Matrix<double, 6, 6> A =
          J * J.transpose() + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity();
      Eigen::VectorXd dq = J.transpose() * A.ldlt().solve(e);
      const double norm = dq.norm();
      if (norm > 0.5) dq *= 0.5 / norm;
      for (int k = 0; k < n; ++k)
        q[joints_[k]] = std::clamp(q[joints_[k]] + dq[k], lo[joints_[k]], hi[joints_[k]]);
    }
  }
  best.status = IkStatus::kNoSolution;
  return best;
}

std::vector<Eigen::VectorXd> IkSolver::BranchSeeds(const Eigen::VectorXd& start, int count,
                                                   int spread, std::uint64_t seed) const {
  const Eigen::VectorXd& lo = model_->lower();
  const Eigen::VectorXd& hi = model_->upper();
  std::vector<Eigen::VectorXd> out = {start};
  const auto add = [&](Eigen::VectorXd q) {
    if (static_cast<int>(out.size()) < count) out.push_back(std::move(q));
  };
  const int n = static_cast<int>(joints_.size());
  if (n > 6 && spread > 0) {
    const int r = joints_[n - 1];
    for (int k = 0; k < spread; ++k) {
      Eigen::VectorXd q = start;
      q[r] = lo[r] + (hi[r] - lo[r]) * (k + 0.5) / spread;
      add(q);
    }
  }
  const auto mirrored = [&](Eigen::VectorXd q, int j) {
    q[j] = std::clamp(lo[j] + hi[j] - q[j], lo[j], hi[j]);
    return q;
  };
  if (n >= 3) {
    // The elbow and the wrist's flip: joints 4 and 6 of a seven-joint arm, 3 and 5 of six.
    const int elbow = joints_[(n - 1) / 2], wrist = joints_[n - 2];
    add(mirrored(start, elbow));
    add(mirrored(start, wrist));
    add(mirrored(mirrored(start, elbow), wrist));
  }
  SeededRandom rng(seed);
  while (static_cast<int>(out.size()) < count) {
    Eigen::VectorXd q = start;
    for (int qi : joints_) q[qi] = rng.Uniform(lo[qi], hi[qi]);
    out.push_back(q);
  }
  out.resize(std::min<std::size_t>(out.size(), static_cast<std::size_t>(std::max(1, count))));
  return out;
}

int IkSolver::ForEachSolution(const Pose& X_BT, const Eigen::VectorXd& start, int seeds,
                              const std::function<bool(const Eigen::VectorXd&)>& accept,
                              double min_distance, const IkOptions& options,
                              const std::function<bool(const Eigen::VectorXd&)>& visit,
                              const std::vector<Eigen::VectorXd>& also) const {
  std::vector<Eigen::VectorXd> found;
  const auto distinct = [&](const Eigen::VectorXd& candidate) {
    return std::all_of(found.begin(), found.end(), [&](const Eigen::VectorXd& q) {
      double d = 0;
      for (int qi : joints_) d = std::max(d, std::abs(q[qi] - candidate[qi]));
      return d >= min_distance;
    });
  };
  if (options.closed_form && closed_form_) {
    if (!WithinReach(X_BT, start)) return 0;
    bool more = true;
    const auto consider = [&](const Eigen::VectorXd& q) {
      if (!distinct(q) || (accept && !accept(q))) return true;
      found.push_back(q);
      return more = visit(q);
    };
    // First, as the numerical search does, the solution nearest each branch seed (the
    // start, `also`, the seeds spread over the branches), each at its own value of the
    // free joint: the arm's natural branches before the odd ones. Then every solution of
    // the sweep, from the start's value (its other branches) outwards.
    std::vector<Eigen::VectorXd> order = BranchSeeds(start, seeds, 3, options.seed);
    order.insert(order.begin() + 1, also.begin(), also.end());
    for (const Eigen::VectorXd& seed : order) {
      if (!more) break;
      ClosedFormCandidates(X_BT, seed, 0, true, [&](const Eigen::VectorXd& q) {
        consider(q);
        return false;
      });
    }
    std::vector<SevenJointIk::NearMiss> near;
    if (more) ClosedFormCandidates(X_BT, start, options.free_samples, true, consider, &near);
    if (!more || !found.empty() || near.empty()) return static_cast<int>(found.size());
    // Nothing accepted, yet some solutions lie just past a joint limit: the pose may be
    // reached with that joint at its limit, between two samples of the free joint, as
    // damped least squares finds it from there (within its tolerances).
    std::sort(near.begin(), near.end(),
              [](const SevenJointIk::NearMiss& a, const SevenJointIk::NearMiss& b) {
                return a.excess < b.excess;
              });
    IkOptions from_miss = options;
    from_miss.closed_form = false;
    from_miss.attempts = 1;
    int polished = 0;
    std::vector<Eigen::VectorXd> tried;
    for (const SevenJointIk::NearMiss& miss : near) {
      if (!more || polished >= kPolishedMisses) break;
      const bool apart = std::all_of(tried.begin(), tried.end(), [&](const Eigen::VectorXd& q) {
        return (q - miss.q).cwiseAbs().maxCoeff() >= min_distance;
      });
      if (!apart) continue;
      tried.push_back(miss.q);
      // A miss whose clamped state is refused is not worth the iterations.
      if (accept && !accept(miss.q)) continue;
      ++polished;
      const IkResult r = Solve(X_BT, miss.q, from_miss, accept);
      if (r.status == IkStatus::kSolved && distinct(r.q)) {
        found.push_back(r.q);
        more = visit(r.q);
      }
    }
    return static_cast<int>(found.size());
  }
  IkOptions one = options;
  one.attempts = 1;  // the seed itself: each seed stands for a branch
  one.closed_form = false;
  std::vector<Eigen::VectorXd> all = BranchSeeds(start, seeds, 3, options.seed);
  all.insert(all.begin() + 1, also.begin(), also.end());
  for (const Eigen::VectorXd& seed : all) {
    const IkResult r = Solve(X_BT, seed, one, accept);
    if (r.status == IkStatus::kOutOfReach) break;
    if (r.status != IkStatus::kSolved || !distinct(r.q)) continue;
    found.push_back(r.q);
    if (!visit(r.q)) break;
  }
  return static_cast<int>(found.size());
}

std::vector<Eigen::VectorXd> IkSolver::Solutions(
    const Pose& X_BT, const Eigen::VectorXd& start, int max_solutions, int seeds,
    const std::function<bool(const Eigen::VectorXd&)>& accept, double min_distance,
    const IkOptions& options) const {
  std::vector<Eigen::VectorXd> out;
  if (max_solutions <= 0) return out;
  ForEachSolution(X_BT, start, seeds, accept, min_distance, options, [&](const Eigen::VectorXd& q) {
    out.push_back(q);
    return static_cast<int>(out.size()) < max_solutions;
  });
  return out;
}

}  // namespace mrtmp::motion
