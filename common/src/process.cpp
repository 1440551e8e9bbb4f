#include "mrtmp/common/process.h"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <random>
#include <thread>

#include <CLI/CLI.hpp>

#include "mrtmp/common/error.h"
#include "mrtmp/common/logging.h"
#include "mrtmp/common/paths.h"

namespace mrtmp {

void StopSignal::RequestStop(int signal_number) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!stop_) signal_ = signal_number;
    stop_ = true;
  }
  cv_.notify_all();
}

bool StopSignal::stop_requested() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stop_;
}

int StopSignal::signal_number() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return signal_;
}

bool StopSignal::WaitFor(std::chrono::duration<double> timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, timeout, [&] { return stop_; });
}

void AddCommonOptions(CLI::App& app, CommonOptions& options) {
  app.add_option("--domain", options.domain_id, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--qos", options.qos_profile,
                 "Fast DDS XML profile file (default: $MRTMP_QOS_PROFILE, else the installed "
                 "qos/mrtmp.xml, which keeps all traffic on this host)")
      ->check(CLI::ExistingFile);
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str();
  app.add_option("--report", options.report_path, "write this process's JSON report here on exit");
}

unsigned long long RandomIncarnation() {
  std::random_device rd;
  return (static_cast<unsigned long long>(rd()) << 32) ^ rd() ^
         static_cast<unsigned long long>(
             std::chrono::steady_clock::now().time_since_epoch().count());
}

std::string HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof(name) - 1) != 0) return "unknown";
  return name;
}

namespace {

// Waits for SIGINT/SIGTERM (blocked in every thread) and turns them into a stop request.
// A second signal, or a stop that takes longer than the grace period, ends the process.
class SignalWatcher {
 public:
  SignalWatcher(StopSignal& stop, double grace_s) : stop_(stop), grace_s_(grace_s) {
    thread_ = std::thread([this] { Loop(); });
  }
  ~SignalWatcher() {
    done_ = true;
    thread_.join();
  }

 private:
  void Loop() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    const timespec tick{0, 100'000'000};
    std::chrono::steady_clock::time_point deadline{};
    while (!done_) {
      const int sig = sigtimedwait(&set, nullptr, &tick);
      if (sig > 0) {
        if (stop_.stop_requested() && stop_.signal_number() != 0) {
          spdlog::warn("second signal {}: exiting now", sig);
          spdlog::default_logger()->flush();
          ::_exit(128 + sig);
        }
        spdlog::info("signal {} received: stopping", sig);
        stop_.RequestStop(sig);
      }
      if (stop_.stop_requested()) {
        const auto now = std::chrono::steady_clock::now();
        if (deadline == std::chrono::steady_clock::time_point{}) {
          deadline = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(grace_s_));
        } else if (now > deadline) {
          spdlog::error("did not stop within {} s: exiting", grace_s_);
          spdlog::default_logger()->flush();
          ::_exit(kExitHung);
        }
      }
    }
  }

  StopSignal& stop_;
  double grace_s_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace

int RunProcess(int argc, char** argv, const ProcessInfo& info,
               const std::function<void(CLI::App&, CommonOptions&)>& add_options,
               const std::function<std::unique_ptr<Role>(const CommonOptions&)>& make_role) {
  // Block the stop signals before any thread exists, so that every thread inherits the
  // mask and only the watcher receives them.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  signal(SIGPIPE, SIG_IGN);

  CommonOptions common;
  common.executable = info.executable;
  common.role = info.role;
  CLI::App app(info.description, info.executable);
  app.set_version_flag("--version", std::string(info.executable) + " 0.1.0");
  AddCommonOptions(app, common);
  if (add_options) add_options(app, common);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }

  try {
    InitLogging(info.role, common.instance, common.log_level);
  } catch (const ConfigError& e) {
    fprintf(stderr, "%s: %s\n", info.executable.c_str(), e.what());
    return kExitUsage;
  }

  StopSignal stop;
  SignalWatcher watcher(stop, common.shutdown_grace);
  int code = kExitFailure;
  if (common.qos_profile.empty()) common.qos_profile = DefaultQosProfile().string();
  try {
    std::unique_ptr<Role> role = make_role(common);
    code = role->Run(stop);
  } catch (const ConfigError& e) {
    spdlog::error("{}", e.what());
    code = kExitUsage;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    code = kExitFailure;
  }
  spdlog::default_logger()->flush();
  return code;
}

}  // namespace mrtmp
