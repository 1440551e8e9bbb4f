#include "mrtmp/deploy/supervisor.h"

#include <signal.h>

#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace mrtmp::deploy {
namespace {

using namespace std::chrono_literals;

void RunToEnd(Supervisor& s) {
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (s.AnyRunning() && std::chrono::steady_clock::now() < end) s.Poll(50ms);
}

TEST(SupervisorTest, PrefixesEveryLineAndReportsExitCodes) {
  std::ostringstream out;
  Supervisor s(out);
  s.Spawn({"a", "/bin/sh", {"-c", "echo one; echo two >&2; printf tail; exit 3"}});
  s.Spawn({"longer", "/bin/sh", {"-c", "echo hi"}});
  RunToEnd(s);
  ASSERT_FALSE(s.AnyRunning());
  EXPECT_EQ(s.children()[0].status(), 3);
  EXPECT_EQ(s.children()[1].status(), 0);
  const std::string text = out.str();
  EXPECT_NE(text.find("a      | one\n"), std::string::npos) << text;
  EXPECT_NE(text.find("a      | two\n"), std::string::npos) << text;
  EXPECT_NE(text.find("a      | tail\n"), std::string::npos) << text;
  EXPECT_NE(text.find("longer | hi\n"), std::string::npos) << text;
}

// The line hook sees each line, without its prefix, before it is written.
TEST(SupervisorTest, TheLineHookSeesEveryLineBeforeItIsWritten) {
  std::ostringstream out;
  Supervisor s(out);
  std::vector<std::string> seen;
  s.set_line_hook([&](std::size_t child, const std::string& line) {
    EXPECT_EQ(child, 0u);
    EXPECT_EQ(out.str().find(line), std::string::npos) << "written before the hook ran";
    seen.push_back(line);
  });
  s.Spawn({"a", "/bin/sh", {"-c", "echo one; echo two; printf tail"}});
  RunToEnd(s);
  EXPECT_EQ(seen, (std::vector<std::string>{"one", "two", "tail"}));
  EXPECT_EQ(out.str(), "a | one\na | two\na | tail\n");
}

TEST(SupervisorTest, MissingExecutableThrowsAndLeavesNothing) {
  std::ostringstream out;
  Supervisor s(out);
  EXPECT_THROW(s.Spawn({"x", "/nonexistent/binary", {}}), std::runtime_error);
  EXPECT_TRUE(s.children().empty());
}

TEST(SupervisorTest, StopAllTermsThenKills) {
  std::ostringstream out;
  Supervisor s(out);
  s.Spawn({"polite", "/bin/sh", {"-c", "sleep 30"}});
  s.Spawn({"stubborn", "/bin/sh", {"-c", "trap '' TERM; while true; do sleep 0.05; done"}});
  s.Poll(200ms);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(s.StopAll(500ms));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  EXPECT_EQ(s.children()[0].term_signal, SIGTERM);
  EXPECT_EQ(s.children()[1].term_signal, SIGKILL);
}

TEST(SupervisorTest, ChildrenHaveTheirOwnProcessGroup) {
  std::ostringstream out;
  Supervisor s(out);
  s.Spawn({"pg", "/bin/sh", {"-c", "ps -o pgid= -p $$; echo pid $$"}});
  RunToEnd(s);
  std::istringstream in(out.str());
  std::string prefix, bar;
  long pgid = 0, pid = 0;
  std::string word;
  in >> prefix >> bar >> pgid >> prefix >> bar >> word >> pid;
  EXPECT_EQ(pgid, pid) << out.str();
}

// A launch prefix that forks (sh -c, sudo) leaves the role a grandchild: stopping the
// child stops what it started too.
TEST(SupervisorTest, StopAllReachesWhatAChildStarted) {
  std::ostringstream out;
  Supervisor s(out);
  s.Spawn({"parent", "/bin/sh", {"-c", "sleep 300 & echo grandchild $!; wait"}});
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (out.str().find('\n') == std::string::npos && std::chrono::steady_clock::now() < end)
    s.Poll(20ms);
  std::istringstream in(out.str());
  std::string prefix, bar, word;
  pid_t grandchild = 0;
  in >> prefix >> bar >> word >> grandchild;
  ASSERT_GT(grandchild, 0) << out.str();
  EXPECT_TRUE(s.StopAll(2000ms));
  // Killed, it is reaped by whoever adopted it; a zombie is gone too.
  const auto alive = [&] {
    std::ifstream stat("/proc/" + std::to_string(grandchild) + "/stat");
    std::string pid, comm, state;
    return stat >> pid >> comm >> state && state != "Z";
  };
  const auto gone_by = std::chrono::steady_clock::now() + 5s;
  while (alive() && std::chrono::steady_clock::now() < gone_by) std::this_thread::sleep_for(20ms);
  EXPECT_FALSE(alive()) << "sleep " << grandchild << " outlived its parent's stop";
}

}  // namespace
}  // namespace mrtmp::deploy
