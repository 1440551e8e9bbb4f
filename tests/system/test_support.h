#pragma once

// Helpers of the system tests: run the real executables, read their reports, look for
// processes left behind.

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mrtmp/common/domain_lock.h"
#include "mrtmp/common/scene.h"
#include "mrtmp/deploy/supervisor.h"

namespace mrtmp::test {

/// Path of an mrtmp executable of this build (of $MRTMP_TEST_BIN_DIR when set).
std::string Bin(const std::string& name);
/// Path inside the source tree.
std::string Source(const std::string& relative);
/// How much longer than usual the tests wait (MRTMP_TEST_TIME_SCALE, at least 1): the roles
/// built with a sanitizer (deploy/tsan.sh) run several times slower. Scales the run limits
/// of RunArgs and every wait of Background (and so of RunCommand).
double TimeScale();

/// A fresh directory for one test.
std::string FreshDir();

/// `mrtmp run` on `domain` with its run directory `dir` and its report in
/// `dir`/report.json, stopped by the launcher after `run_limit`.
std::vector<std::string> RunArgs(const DomainLock& domain, const std::string& dir,
                                 std::chrono::seconds run_limit);

struct Outcome {
  int status = -1;
  std::string output;  // stdout and stderr, merged
};

/// Runs a command to its end (killed after `timeout`, which only catches a hang).
Outcome RunCommand(const std::string& exe, const std::vector<std::string>& args,
                   std::chrono::seconds timeout = std::chrono::seconds(180));

/// Runs children in the background and collects their output.
class Background {
 public:
  Background() : supervisor_(out_) {}
  std::size_t Start(const std::string& name, const std::string& exe,
                    const std::vector<std::string>& args);
  /// Polls until `pred` holds or `timeout` passes; returns pred().
  bool WaitFor(const std::function<bool()>& pred, std::chrono::milliseconds timeout);
  /// Polls until every child ended or `timeout` passes; returns true when all ended.
  bool WaitAll(std::chrono::milliseconds timeout);
  std::string output() const { return out_.str(); }
  const deploy::Child& child(std::size_t i) const { return supervisor_.children()[i]; }
  deploy::Supervisor& supervisor() { return supervisor_; }

 private:
  std::ostringstream out_;
  deploy::Supervisor supervisor_;
};

/// Pids of live processes whose command line holds "--domain <domain>".
std::vector<pid_t> ProcessesOnDomain(int domain);

nlohmann::json ReadJson(const std::string& path);

/// The report of the process named `name` ("world", "allocator", "agent r1") in a run report.
const nlohmann::json& ProcessReport(const nlohmann::json& run, const std::string& name);

/// A role started by hand: its name ("world", "agent r1"), its child in a Background and
/// its report file.
struct StartedRole {
  std::string name;
  std::size_t index;
  std::string report;
};

/// The account `mrtmp run` would give of roles started by hand, once they ended: their
/// processes with their reports, the world's scene, success when every one exited 0 and
/// the allocator says the run succeeded. For ExpectHealthyRun.
nlohmann::json AssembleRun(const Background& bg, const std::vector<StartedRole>& roles);

/// What a user checks after a run (a report as `mrtmp run` writes it): it succeeded, each
/// role was its own process, every agent rebuilt exactly the scene the world served, knows
/// its arm and got the announcement. Uses gtest assertions.
void ExpectHealthyRun(const nlohmann::json& run, const std::vector<std::string>& robots);

/// Each agent of a work-cell run (`robots`) of cells simulated apart read its own cell's
/// states only: it heard no arm of another cell (reports' `received.arm_samples`) while
/// its own cell's arms were heard, and the scene it rebuilt holds the objects that
/// started on its own cell's table (its digest is that of `scene` with only those).
/// Uses gtest assertions.
void ExpectAgentsReadTheirOwnCellOnly(const nlohmann::json& run, const Scene& scene,
                                      const std::vector<std::string>& robots);

}  // namespace mrtmp::test
