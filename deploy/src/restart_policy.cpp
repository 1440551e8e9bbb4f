#include "mrtmp/deploy/restart_policy.h"

#include <algorithm>

namespace mrtmp::deploy {

bool RestartPolicy::Restartable(const std::string& role) const {
  const std::string policy = role == "agent" ? "agents" : role;
  return std::find(restart_.begin(), restart_.end(), policy) != restart_.end();
}

RestartPolicy::Decision RestartPolicy::OnDeath(const std::string& name, const std::string& role,
                                               bool killed, int status) {
  Decision d;
  if (status == 0) return d;
  const bool agent = role == "agent";
  const bool restartable = killed && Restartable(role);
  if (!agent && !restartable) return d;
  if (restartable && restarts_[name] < kMaxRestarts) {
    const int n = restarts_[name]++;
    d.verdict = Verdict::kRestart;
    d.delay_s = static_cast<double>(1 << std::min(n, 3));
    d.restart = n + 1;
    return d;
  }
  d.verdict = agent ? Verdict::kGoOnWithout : Verdict::kFault;
  return d;
}

int RestartPolicy::restarts(const std::string& name) const {
  const auto it = restarts_.find(name);
  return it == restarts_.end() ? 0 : it->second;
}

}  // namespace mrtmp::deploy
