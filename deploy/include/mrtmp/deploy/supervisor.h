#pragma once

/// @file
/// Runs child processes for the launcher: each in its own process group, killed by the
/// kernel if the launcher dies (PR_SET_PDEATHSIG, even on SIGKILL), with its output
/// streamed line by line behind a name prefix.
///
/// Thread safety: none; one thread drives a Supervisor. Spawn() must be called from the
/// thread that lives as long as the process (the death signal follows the forking thread).

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace mrtmp::deploy {

/// What to start.
struct ChildSpec {
  std::string name;               ///< prefix of its output lines, e.g. "agent r1"
  std::string path;               ///< executable
  std::vector<std::string> args;  ///< arguments (without argv[0])
};

/// A started child and, once it ended, how.
struct Child {
  ChildSpec spec;
  pid_t pid = -1;
  bool running = true;
  int exit_code = -1;   ///< when it exited normally
  int term_signal = 0;  ///< when a signal ended it
  std::chrono::steady_clock::time_point started;
  std::chrono::steady_clock::time_point ended;
  double cpu_s = 0;     ///< once ended: user + system CPU seconds (with its reaped children)
  long max_rss_kb = 0;  ///< once ended: peak resident set size

  /// Exit status the way a shell reports it: the code, or 128 + signal.
  int status() const { return term_signal ? 128 + term_signal : exit_code; }
};

class Supervisor {
 public:
  /// Output lines of the children go to `out`, as "<name padded> | <line>".
  explicit Supervisor(std::ostream& out) : out_(out) {}

  /// Called with every output line of child `child` (without its prefix) just before it
  /// is written.
  using LineHook = std::function<void(std::size_t child, const std::string& line)>;
  void set_line_hook(LineHook hook) { line_hook_ = std::move(hook); }
  ~Supervisor();  // kills and reaps whatever still runs
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  /// Starts a child. Throws std::runtime_error when it cannot be started (no such
  /// executable, fork failure); nothing is left running then.
  std::size_t Spawn(const ChildSpec& spec);

  /// Streams output for up to `timeout` and reaps. Returns the indices of the children
  /// that ended during the call.
  std::vector<std::size_t> Poll(std::chrono::milliseconds timeout);

  /// Sends `signal` to every running child's process group: what a child started (a
  /// launch prefix such as `sh -c` or `sudo`) gets it too.
  void SignalAll(int signal);

  /// Signals every running child with SIGTERM, waits up to `grace` streaming their output,
  /// then SIGKILLs what is left and reaps it. Returns true when all stopped within grace.
  bool StopAll(std::chrono::milliseconds grace);

  bool AnyRunning() const;
  const std::vector<Child>& children() const { return children_; }

 private:
  struct Pipe {
    int fd = -1;
    std::string partial;
  };
  void Drain(std::size_t i, bool flush_partial);
  void Reap(std::vector<std::size_t>& ended);

  void Emit(std::size_t i, const std::string& name, const std::string& line);

  std::ostream& out_;
  LineHook line_hook_;
  std::vector<Child> children_;
  std::vector<Pipe> pipes_;
  std::size_t name_width_ = 0;
};

/// Pids of live processes (other than this one) whose command line holds each of `runs`
/// as adjacent arguments, e.g. {{"--domain", "7"}, {"--robot", "r1"}}; with `comm`, only
/// those whose command name (/proc/PID/comm, at most 15 characters) is its first 15.
std::vector<pid_t> FindProcesses(const std::vector<std::vector<std::string>>& runs,
                                 const std::string& comm = "");

}  // namespace mrtmp::deploy
