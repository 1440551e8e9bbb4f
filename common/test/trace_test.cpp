#include "mrtmp/common/trace.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "mrtmp/common/error.h"

namespace mrtmp {
namespace {

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/trace_" + std::to_string(::getpid()) + "_" + name;
}

TEST(TraceTest, EventsCarryTimeSourceAndKindAndARestartAppends) {
  const std::string path = TempPath("append");
  std::filesystem::remove(path);
  {
    TraceWriter w(path, "world");
    EXPECT_TRUE(w.enabled());
    w.Write("scene", {{"name", "demo"}});
  }
  {
    TraceWriter w(path, "world");  // a restarted world goes on in the same file
    w.Write("world", {{"sim_time", 1.5}});
  }
  const auto events = ReadTrace(path);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0]["kind"], "scene");
  EXPECT_EQ(events[0]["name"], "demo");
  EXPECT_EQ(events[1]["kind"], "world");
  EXPECT_EQ(events[1]["source"], "world");
  EXPECT_LE(events[0]["t"].get<double>(), events[1]["t"].get<double>());
  EXPECT_NEAR(events[1]["t"].get<double>(), TraceNow(), 60.0);
}

TEST(TraceTest, AWriterWithoutPathWritesNothing) {
  TraceWriter w;
  EXPECT_FALSE(w.enabled());
  w.Write("world", {});  // no effect, no throw
  TraceWriter named("", "r1");
  EXPECT_FALSE(named.enabled());
}

TEST(TraceTest, AnUnwritableFileIsAConfigErrorNamingIt) {
  try {
    TraceWriter w("/nonexistent-dir/trace.jsonl", "r1");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.source(), "/nonexistent-dir/trace.jsonl");
  }
}

// Lines from several threads never interleave.
TEST(TraceTest, ConcurrentWritesStayWholeLines) {
  const std::string path = TempPath("threads");
  std::filesystem::remove(path);
  {
    TraceWriter w(path, "r1");
    std::vector<std::thread> threads;
    for (int k = 0; k < 4; ++k) {
      threads.emplace_back([&, k] {
        for (int i = 0; i < 200; ++i) w.Write("action", {{"what", std::string(100, 'a' + k)}});
      });
    }
    for (auto& t : threads) t.join();
  }
  EXPECT_EQ(ReadTrace(path).size(), 800u);
}

// The merge orders the sources' events by time and leaves out a line cut off by a kill.
TEST(TraceTest, MergeOrdersByTimeAndSkipsCutOffLines) {
  const std::string a = TempPath("a"), b = TempPath("b"), out = TempPath("merged");
  {
    std::ofstream f(a);
    f << R"({"t": 1.0, "source": "world", "kind": "scene"})"
      << "\n"
      << R"({"t": 3.0, "source": "world", "kind": "world"})"
      << "\n"
      << R"({"t": 4.0, "source": "wor)";  // cut off
  }
  {
    std::ofstream f(b);
    f << R"({"t": 2.0, "source": "r1", "kind": "plan"})"
      << "\n"
      << R"({"t": 3.0, "source": "r1", "kind": "action"})"
      << "\n";
  }
  const TraceMerge m = MergeTraces({a, b, TempPath("missing")}, out);
  EXPECT_EQ(m.events, 4u);
  EXPECT_EQ(m.skipped, 1u);
  const auto events = ReadTrace(out);
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[0]["kind"], "scene");
  EXPECT_EQ(events[1]["kind"], "plan");
  EXPECT_EQ(events[2]["kind"], "world") << "equal times keep the input order";
  EXPECT_EQ(events[3]["kind"], "action");
}

// A process killed in the middle of a line leaves it cut off; the restarted one ends that
// line first, so only the cut-off event is lost, not its own first one.
TEST(TraceTest, ARestartAfterACutOffLineLosesOnlyThatLine) {
  const std::string path = TempPath("cut"), out = TempPath("cut-merged");
  std::ofstream(path) << R"({"t": 1.0, "source": "world", "kind": "scene"})"
                      << "\n"
                      << R"({"t": 2.0, "source": "world", "ki)";
  {
    TraceWriter w(path, "world");
    w.Write("scene", {{"again", true}});
  }
  const TraceMerge m = MergeTraces({path}, out);
  EXPECT_EQ(m.events, 2u);
  EXPECT_EQ(m.skipped, 1u);
  EXPECT_TRUE(ReadTrace(out).back()["again"].get<bool>());
}

TEST(TraceTest, PosesAndValuesAreRoundedTo10Micrometres) {
  EXPECT_DOUBLE_EQ(TraceRound(0.123456789), 0.12346);
  const nlohmann::json p = TracePose(MakePose({0.1234567, 0, 1}, 0, 0, 0));
  ASSERT_EQ(p.size(), 7u);
  EXPECT_DOUBLE_EQ(p[0].get<double>(), 0.12346);
  EXPECT_DOUBLE_EQ(p[3].get<double>(), 1.0) << "qw of the identity rotation";
  EXPECT_EQ(p.dump(), "[0.12346,0.0,1.0,1.0,0.0,0.0,0.0]");
}

TEST(TraceTest, ReadingABadTraceNamesTheFileAndLine) {
  const std::string path = TempPath("bad");
  {
    std::ofstream f(path);
    f << R"({"t": 1.0, "source": "world", "kind": "scene"})"
      << "\n"
      << R"({"t": 2.0, "kind": "world"})"
      << "\n";
  }
  try {
    ReadTrace(path);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.source(), path);
    EXPECT_EQ(e.field(), "line 2.source");
  }
  EXPECT_THROW(ReadTrace(TempPath("does-not-exist")), ConfigError);
}

}  // namespace
}  // namespace mrtmp
