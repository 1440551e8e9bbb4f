#pragma once

/// @file
/// Which role process that dies during a run comes back, and when (`mrtmp run
/// --restart`). The launcher asks it for every death; it keeps no clock of its own.

#include <map>
#include <string>
#include <vector>

namespace mrtmp::deploy {

/// A role killed by a signal during the run is restarted, if its policy name ("agents",
/// "allocator", "world") is among `restart`, 1, 2, 4 and then every 8 s after its death,
/// at most 5 times. A role that exits with a status of its own is not: it said why it
/// stopped. An agent that is not restarted is a loss the run goes on without (its targets
/// go to the others); the allocator and the world are not.
class RestartPolicy {
 public:
  static constexpr int kMaxRestarts = 5;

  explicit RestartPolicy(std::vector<std::string> restart) : restart_(std::move(restart)) {}

  enum class Verdict {
    kNotAFault,    ///< it exited cleanly, or with a status of its own: the caller decides
    kRestart,      ///< start it again after `delay_s`
    kGoOnWithout,  ///< an agent lost for good: the run goes on
    kFault,        ///< killed, restarts used up: the caller decides as for kNotAFault
  };
  struct Decision {
    Verdict verdict = Verdict::kNotAFault;
    double delay_s = 0;  ///< kRestart
    int restart = 0;     ///< kRestart: which restart of this process (1 for the first)
  };

  /// Process `name` of `role` ("agent", "allocator", "world") ended during the run with
  /// `status` (0: cleanly), `killed` when a signal ended it.
  Decision OnDeath(const std::string& name, const std::string& role, bool killed, int status);

  /// Restarts granted to process `name` so far.
  int restarts(const std::string& name) const;

 private:
  bool Restartable(const std::string& role) const;

  std::vector<std::string> restart_;
  std::map<std::string, int> restarts_;
};

}  // namespace mrtmp::deploy
