#include "mrtmp/common/process.h"

#include <pthread.h>
#include <signal.h>
#include <execinfo.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <random>
#include <thread>

#include <yaml-cpp/yaml.h>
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
                 "Fast DDS XML file with the participant profile (default: $MRTMP_QOS_PROFILE, "
                 "else the installed qos/mrtmp.xml, which keeps all traffic on this host)")
      ->check(CLI::ExistingFile);
  app.add_option("--topic-qos", options.topic_qos,
                 "Fast DDS XML file with the per-topic QoS profiles (default: $MRTMP_TOPIC_QOS, "
                 "else the installed qos/topics.xml)")
      ->check(CLI::ExistingFile);
  app.add_option("--security", options.security_dir,
                 "DDS-Security: directory made by deploy/security/make-security.sh; the process "
                 "authenticates with its own certificate there and meets only peers of the same CA")
      ->check(CLI::ExistingDirectory);
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str();
  app.add_option("--report", options.report_path, "write this process's JSON report here on exit");
  app.add_option("--trace", options.trace_path,
                 "append this process's trace events (JSON lines, see mrtmp view) to this file");
}

unsigned long long RandomIncarnation() {
  std::random_device rd;
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  return (static_cast<unsigned long long>(ms) << 16) | (rd() & 0xffffu);
}

std::string HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof(name) - 1) != 0) return "unknown";
  return name;
}

namespace {

// --config FILE.yaml: option values in YAML, keyed by long option name ("domain: 7");
// a subcommand's options sit in a map under its name ("run: {objects: 16}"). Options on
// the command line win over the file.
class YamlConfig : public CLI::Config {
 public:
  explicit YamlConfig(const CLI::Option* const* option) : option_(option) {}

  std::string to_config(const CLI::App* app, bool default_also, bool,
                        std::string prefix) const override {
    std::string out;
    for (const CLI::Option* opt : app->get_options()) {
      if (opt->get_lnames().empty() || !opt->get_configurable()) continue;
      const auto values = opt->reduced_results();
      if (values.empty() && !default_also) continue;
      out += prefix + opt->get_lnames()[0] + ": " +
             (values.empty() ? opt->get_default_str() : values[0]) + "\n";
    }
    return out;
  }

  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override {
    const std::string file = *option_ ? (*option_)->as<std::string>() : std::string("config");
    std::vector<CLI::ConfigItem> items;
    try {
      const YAML::Node root = YAML::Load(input);
      if (root.IsNull()) return items;
      if (!root.IsMap()) throw CLI::ConversionError(file + ": a config file must be a YAML map");
      Collect(root, {}, items, file);
    } catch (const YAML::Exception& e) {
      throw CLI::ConversionError(file + ": not valid YAML: " + e.what());
    }
    return items;
  }

 private:
  static void Collect(const YAML::Node& map, const std::vector<std::string>& parents,
                      std::vector<CLI::ConfigItem>& items, const std::string& file) {
    for (const auto& kv : map) {
      CLI::ConfigItem item;
      item.parents = parents;
      item.name = kv.first.as<std::string>();
      const YAML::Node& v = kv.second;
      if (v.IsMap()) {
        auto nested = parents;
        nested.push_back(item.name);
        Collect(v, nested, items, file);
        continue;
      }
      if (v.IsSequence()) {
        for (const auto& e : v) item.inputs.push_back(e.as<std::string>());
      } else if (v.IsScalar()) {
        item.inputs.push_back(v.Scalar());
      } else {
        throw CLI::ConversionError(file + ": " + item.name + ": expected a value or a list");
      }
      items.push_back(std::move(item));
    }
  }

  const CLI::Option* const* option_;
};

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

// A process that crashes says where: the signal and the stack, as frames of the
// executable and its libraries (addr2line -e <file> <offset> names the line), on
// stderr, which the launcher keeps in the run's log. Then it dies of the same signal, so
// that its exit status stays what its supervisor expects. Only async-signal-safe calls
// (backtrace was called once at install, so that it allocates no more).
extern "C" void OnFatalSignal(int signal_number) {
  const auto put = [](const char* text) {
    std::size_t n = 0;
    while (text[n]) ++n;
    (void)!::write(STDERR_FILENO, text, n);
  };
  char pid[24];  // the pid in decimal, without printf
  char* p = pid + sizeof pid;
  *--p = 0;
  for (long v = ::getpid(); p == pid + sizeof pid - 1 || v > 0; v /= 10) *--p = '0' + v % 10;
  put("\n*** pid ");
  put(p);
  put(signal_number == SIGSEGV   ? ": fatal signal 11 (SIGSEGV); stack:\n"
      : signal_number == SIGBUS  ? ": fatal signal 7 (SIGBUS); stack:\n"
      : signal_number == SIGFPE  ? ": fatal signal 8 (SIGFPE); stack:\n"
                                 : ": fatal signal 4 (SIGILL); stack:\n");
  void* frames[64];
  const int depth = ::backtrace(frames, 64);
  ::backtrace_symbols_fd(frames, depth, STDERR_FILENO);
  ::signal(signal_number, SIG_DFL);
  ::raise(signal_number);
}

}  // namespace

void InstallCrashReporter() {
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
  return;  // the sanitizer's own handler reports a crash better
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  return;
#endif
  void* warm[1];
  (void)::backtrace(warm, 1);  // loads libgcc's unwinder now, not in the handler
  struct sigaction action {};
  action.sa_handler = OnFatalSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  for (int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL}) ::sigaction(s, &action, nullptr);
}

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
  InstallCrashReporter();

  CommonOptions common;
  common.executable = info.executable;
  common.role = info.role;
  CLI::App app(info.description, info.executable);
  app.set_version_flag("--version", std::string(info.executable) + " " + MRTMP_VERSION);
  CLI::Option* config = app.set_config("--config", "", "read option values from a YAML file");
  app.config_formatter(std::make_shared<YamlConfig>(&config));
  app.allow_config_extras(CLI::config_extras_mode::error);
  AddCommonOptions(app, common);
  if (add_options) add_options(app, common);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_name() == "ConfigError" && config->count() > 0) {
      // CLI11 says "INI was not able to parse <field>"; name the file and the field.
      const std::string what = e.what();
      const auto at = what.rfind("parse ");
      const std::string field = at == std::string::npos ? what : what.substr(at + 6);
      std::fprintf(stderr, "%s: %s: unknown option (expected a long option name of %s)\n",
                   config->as<std::string>().c_str(), field.c_str(), info.executable.c_str());
      return kExitUsage;
    }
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
  if (common.topic_qos.empty()) common.topic_qos = DefaultTopicQos().string();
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
  FlushLogs();
  return code;
}

}  // namespace mrtmp
