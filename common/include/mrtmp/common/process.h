#pragma once

/// @file
/// The process skeleton every mrtmp executable shares: command line (CLI11, --help),
/// logging, SIGINT/SIGTERM handling, a bounded shutdown and a thin main.
///
/// Exit codes: 0 done, 1 failed, 2 bad configuration or command line, 128+N stopped by
/// signal N before finishing, 3 did not stop within the shutdown grace period.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

namespace CLI {
class App;
}

namespace mrtmp {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitHung = 3;

/// Options every mrtmp process takes, and what RunProcess knows of the process.
struct CommonOptions {
  std::string executable;   ///< filled by RunProcess
  std::string role;         ///< filled by RunProcess
  int domain_id = 0;        ///< --domain: DDS domain id
  std::string qos_profile;  ///< --qos: participant profile file (default: DefaultQosProfile())
  std::string topic_qos;    ///< --topic-qos: per-topic QoS file (default: DefaultTopicQos())
  std::string log_level = "info";
  std::string security_dir;  ///< --security: DDS-Security material (deploy/security); empty: off
  std::string report_path;   ///< --report: write this process's JSON report here on exit
  std::string trace_path;    ///< --trace: append this process's trace events here (trace.h)
  std::string instance;      ///< instance name in log lines (agents: the robot id)
  double shutdown_grace = 10.0;  ///< s allowed for a clean stop before the process gives up
};

/// A stop request shared between the signal handler and a role. Thread-safe.
class StopSignal {
 public:
  /// Requests a stop; `signal_number` is 0 for a stop requested by the program itself.
  void RequestStop(int signal_number = 0);
  bool stop_requested() const;
  /// The signal that requested the stop, 0 if none.
  int signal_number() const;
  /// Waits up to `timeout`; returns true when a stop was requested.
  bool WaitFor(std::chrono::duration<double> timeout) const;

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  bool stop_ = false;
  int signal_ = 0;
};

/// One process role. Run() returns the process's exit code.
class Role {
 public:
  virtual ~Role() = default;
  /// Runs until the role is done or `stop` is requested.
  virtual int Run(StopSignal& stop) = 0;
};

/// Identifies an executable.
struct ProcessInfo {
  std::string executable;   ///< e.g. "mrtmp-world"
  std::string role;         ///< e.g. "world", used in log lines
  std::string description;  ///< shown by --help
};

/// On SIGSEGV, SIGBUS, SIGFPE or SIGILL the process writes the signal and its stack to
/// stderr (frames as file(+offset), for addr2line), then dies of the same signal.
/// RunProcess installs it; not under a sanitizer, whose handler reports better.
void InstallCrashReporter();

/// The body of every main(). Adds the common options and the role's own (through
/// `add_options`), parses the command line, sets up logging and signal handling, makes
/// the role with `make_role` and runs it. ConfigError -> exit 2 with its message;
/// any other exception -> exit 1.
int RunProcess(int argc, char** argv, const ProcessInfo& info,
               const std::function<void(CLI::App&, CommonOptions&)>& add_options,
               const std::function<std::unique_ptr<Role>(const CommonOptions&)>& make_role);

/// Adds --domain, --qos, --topic-qos, --security, --log-level, --report to an app (RunProcess does
/// this).
void AddCommonOptions(CLI::App& app, CommonOptions& options);

/// A process incarnation (an agent's epoch): the wall clock in milliseconds in the high
/// 48 bits and 16 random bits below, so that a process started later has a larger one
/// (a restarted agent's commands supersede its predecessor's, whose are refused as
/// stale) and two started in the same millisecond still differ.
unsigned long long RandomIncarnation();

/// This host's name.
std::string HostName();

}  // namespace mrtmp
