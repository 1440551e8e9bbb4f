#include "mrtmp/common/process.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <CLI/CLI.hpp>

namespace mrtmp {
namespace {

// A role that records what it was given and returns a code.
class Probe : public Role {
 public:
  Probe(int code, bool wait_for_stop) : code_(code), wait_(wait_for_stop) {}
  int Run(StopSignal& stop) override {
    if (!wait_) return code_;
    while (!stop.WaitFor(std::chrono::milliseconds(10))) {
    }
    return 128 + stop.signal_number();
  }

 private:
  int code_;
  bool wait_;
};

struct Result {
  int code = -1;
  CommonOptions common;
  double speed = 0;
};

Result RunProbe(std::vector<std::string> args, int role_code = 0, bool wait_for_stop = false) {
  args.insert(args.begin(), "probe");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  Result r;
  r.code = RunProcess(
      static_cast<int>(argv.size()), argv.data(), {"probe", "probe", "a probe"},
      [&](CLI::App& app, CommonOptions&) { app.add_option("--speed", r.speed); },
      [&](const CommonOptions& common) {
        r.common = common;
        return std::make_unique<Probe>(role_code, wait_for_stop);
      });
  return r;
}

std::string WriteConfig(const std::string& text) {
  static int n = 0;
  // Unique across the test processes ctest runs in parallel.
  const std::string path = ::testing::TempDir() + "/probe_config_" + std::to_string(::getpid()) +
                           "_" + std::to_string(n++) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

TEST(ProcessTest, ReturnsTheRolesCodeAndFillsCommonOptions) {
  const Result r = RunProbe({"--domain", "12", "--log-level", "warn"}, 7);
  EXPECT_EQ(r.code, 7);
  EXPECT_EQ(r.common.domain_id, 12);
  EXPECT_EQ(r.common.role, "probe");
  EXPECT_FALSE(r.common.qos_profile.empty()) << "the default profile is filled in";
  EXPECT_FALSE(r.common.topic_qos.empty());
}

TEST(ProcessTest, BadCommandLineIsExitTwo) {
  EXPECT_EQ(RunProbe({"--domain", "999"}).code, kExitUsage);
  EXPECT_EQ(RunProbe({"--no-such-option"}).code, kExitUsage);
  EXPECT_EQ(RunProbe({"--log-level", "chatty"}).code, kExitUsage);
  EXPECT_EQ(RunProbe({"--help"}).code, kExitOk);
}

TEST(ProcessTest, YamlConfigFileSetsOptionsAndTheCommandLineWins) {
  const std::string file = WriteConfig("domain: 42\nspeed: 2.5\n");
  Result r = RunProbe({"--config", file});
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.common.domain_id, 42);
  EXPECT_DOUBLE_EQ(r.speed, 2.5);
  r = RunProbe({"--config", file, "--domain", "5"});
  EXPECT_EQ(r.common.domain_id, 5);
}

TEST(ProcessTest, BadYamlConfigIsExitTwo) {
  EXPECT_EQ(RunProbe({"--config", WriteConfig("domian: 3\n")}).code, kExitUsage);  // unknown key
  EXPECT_EQ(RunProbe({"--config", WriteConfig("domain: [1, 2\n")}).code, kExitUsage);
  EXPECT_EQ(RunProbe({"--config", WriteConfig("- a\n- b\n")}).code, kExitUsage);
  EXPECT_EQ(RunProbe({"--config", "/nonexistent/config.yaml"}).code, kExitUsage);
}

TEST(ProcessTest, SigtermStopsTheRole) {
  // As in a real main, no thread exists before RunProcess blocks the signal; this test's
  // own thread must block it too, or the signal could land there.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread killer([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ::kill(::getpid(), SIGTERM);
  });
  const Result r = RunProbe({}, 0, true);
  killer.join();
  EXPECT_EQ(r.code, 128 + SIGTERM);
}

// A process started later has a larger incarnation (an agent's epoch), so that the world
// can refuse a dead predecessor's commands as stale; two at once still differ.
// A crash names itself and its stack on stderr, and the process still dies of its
// signal (the launcher tells faults by the exit status).
TEST(ProcessTest, ACrashWritesItsSignalAndStackAndDiesOfIt) {
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
  GTEST_SKIP() << "the sanitizer's handler reports crashes";
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "the sanitizer's handler reports crashes";
#endif
  int out[2];
  ASSERT_EQ(::pipe(out), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::dup2(out[1], STDERR_FILENO);
    ::close(out[0]);
    InstallCrashReporter();
    ::raise(SIGSEGV);
    ::_exit(0);  // not reached
  }
  ::close(out[1]);
  std::string text;
  char buffer[4096];
  for (ssize_t n; (n = ::read(out[0], buffer, sizeof buffer)) > 0;) text.append(buffer, n);
  ::close(out[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << status;
  EXPECT_EQ(WTERMSIG(status), SIGSEGV);
  EXPECT_NE(text.find("fatal signal 11 (SIGSEGV); stack:"), std::string::npos) << text;
  EXPECT_NE(text.find("common_test"), std::string::npos) << "frames of the executable: " << text;
}

TEST(ProcessTest, IncarnationsGrowWithTimeAndDiffer) {
  const unsigned long long a = RandomIncarnation();
  std::this_thread::sleep_for(std::chrono::milliseconds(3));
  const unsigned long long b = RandomIncarnation();
  EXPECT_LT(a, b);
  std::set<unsigned long long> seen;
  for (int i = 0; i < 100; ++i) seen.insert(RandomIncarnation());
  EXPECT_GT(seen.size(), 90u);
}

}  // namespace
}  // namespace mrtmp
