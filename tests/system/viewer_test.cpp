// A run's trace, replayed in a real browser: `mrtmp view` writes the page, headless
// Chromium (Debian's chromium) loads it from the file, renders it with WebGL, and the
// page's status element says what it drew.
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include "mrtmp/common/trace.h"
#include "test_support.h"

namespace mrtmp::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kChromium = "/usr/bin/chromium";

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Chromium headless on `url`, in a profile of its own; the rest of `args` says what to do.
// The test runs in a network namespace with only lo (ISOLATED), and the page asks for
// nothing anyway.
Outcome Chromium(const std::string& dir, const std::string& url, const std::string& what) {
  const std::string command = std::string(kChromium) +
                              " --headless --no-sandbox --no-first-run"
                              " --use-angle=swiftshader --enable-unsafe-swiftshader"
                              " --disable-background-networking --disable-component-update"
                              " --disable-sync --disable-extensions --mute-audio"
                              " --user-data-dir=" +
                              dir +
                              "/chromium-profile --window-size=1280,800"
                              " --virtual-time-budget=5000 " +
                              what + " '" + url + "'";
  return RunCommand("/bin/sh", {"-c", command}, 40s);
}

// The page's account of what it drew with the timeline at `fraction`, as its status
// element holds it after the page ran.
json DrawnAt(const std::string& dir, const std::string& page, double fraction) {
  const std::string dom = dir + "/dom-" + std::to_string(fraction) + ".html";
  const Outcome out =
      Chromium(dir, "file://" + page + "?scrub=" + std::to_string(fraction), "--dump-dom > " + dom);
  EXPECT_EQ(out.status, 0) << out.output;
  const std::string html = ReadAll(dom);
  const std::string open = "<pre id=\"mrtmp-status\">";
  const std::size_t a = html.find(open);
  const std::size_t b = html.find("</pre>", a);
  if (a == std::string::npos || b == std::string::npos) {
    ADD_FAILURE() << "no status element in the page Chromium ran:\n" << html.substr(0, 2000);
    return json::object();
  }
  std::string text = html.substr(a + open.size(), b - a - open.size());
  // The serialised DOM escapes &, < and > in text.
  for (const auto& [entity, c] : {std::pair{"&lt;", "<"}, {"&gt;", ">"}, {"&amp;", "&"}}) {
    for (std::size_t at = text.find(entity); at != std::string::npos;
         at = text.find(entity, at + 1))
      text.replace(at, std::string(entity).size(), c);
  }
  return json::parse(text);
}

TEST(ViewerTest, AHeadlessBrowserDrawsTheRunAndScrubbingChangesTheFrame) {
#ifndef MRTMP_HAVE_VIEWER
  GTEST_SKIP() << "built with MRTMP_BUILD_VIEWER=OFF";
#endif
  ASSERT_TRUE(fs::exists(kChromium)) << "deploy/install-deps.sh installs chromium";
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  std::vector<std::string> args = RunArgs(domain, dir, 60s);
  for (const char* a : {"--objects", "10", "--num-targets", "2", "--seed", "4"}) args.push_back(a);
  const Outcome run = RunCommand(Bin("mrtmp"), args, 90s);
  ASSERT_EQ(run.status, 0) << run.output;
  const std::string trace = dir + "/trace.jsonl";
  ASSERT_NE(run.output.find("to see the run: mrtmp view " + trace), std::string::npos)
      << run.output;

  const std::string page = dir + "/replay.html";
  const Outcome view = RunCommand(Bin("mrtmp"), {"view", trace, "-o", page});
  ASSERT_EQ(view.status, 0) << view.output;
  ASSERT_TRUE(fs::exists(page));

  // What the page must draw: the scene's objects and arms.
  std::set<std::string> objects, robots;
  for (const auto& e : ReadTrace(trace)) {
    if (e["kind"] != "scene") continue;
    for (const auto& o : e["scene"]["objects"]) objects.insert(o["id"]);
    for (const auto& r : e["robots"]) robots.insert(r["id"]);
    break;
  }
  ASSERT_EQ(objects.size(), 10u);
  ASSERT_EQ(robots, (std::set<std::string>{"r1", "r2"}));

  const json start = DrawnAt(dir, page, 0.0);
  const json end = DrawnAt(dir, page, 1.0);
  for (const json* s : {&start, &end}) {
    ASSERT_TRUE(s->value("webgl", false)) << s->dump();
    EXPECT_EQ(s->value("clock", ""), "sim") << "the timeline follows simulated time by default";
    EXPECT_EQ(s->value("error", "?"), "");
    std::set<std::string> drawn;
    for (const auto& o : (*s)["objects"]) drawn.insert(o["id"]);
    EXPECT_EQ(drawn, objects);
    std::set<std::string> arms;
    for (const auto& a : (*s)["arms"]) {
      arms.insert(a["id"]);
      EXPECT_GE(a["links"].get<int>(), 8) << "every link of the Panda, posed by its kinematics";
    }
    EXPECT_EQ(arms, robots);
  }
  // Scrubbing from the start to the end moves through the run: another world state, the
  // targets picked, and the objects that were moved somewhere else.
  EXPECT_EQ(start["frame"], 0);
  EXPECT_EQ(end["frame"].get<int>(), end["frames"].get<int>() - 1);
  EXPECT_GT(end["frames"].get<int>(), 10);
  EXPECT_TRUE(start["picked"].empty());
  EXPECT_EQ(end["picked"].size(), 2u) << end["picked"].dump();
  int moved = 0;
  for (std::size_t i = 0; i < start["objects"].size(); ++i) {
    const auto& a = start["objects"][i]["position"];
    const auto& b = end["objects"][i]["position"];
    const double d = std::hypot(a[0].get<double>() - b[0].get<double>(),
                                a[1].get<double>() - b[1].get<double>());
    if (d > 0.05) ++moved;
  }
  EXPECT_GE(moved, 2) << "at least the two targets left their places";
  std::set<std::string> colours_at_start;
  for (const auto& o : start["objects"]) colours_at_start.insert(o["colour"]);
  EXPECT_TRUE(colours_at_start.count("target")) << start.dump();

  // And a picture of the middle of the run, for people to look at.
  const std::string shot = dir + "/replay.png";
  const Outcome picture = Chromium(dir, "file://" + page + "?scrub=0.5", "--screenshot=" + shot);
  ASSERT_EQ(picture.status, 0) << picture.output;
  const std::string png = ReadAll(shot);
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_GT(png.size(), 20000u) << "a 1280x800 picture of a table, objects and arms";
  std::error_code ec;
  fs::copy_file(shot, MRTMP_BUILD_DIR "/viewer_test.png", fs::copy_options::overwrite_existing, ec);
  std::cout << "screenshot: " << shot << " (copied to " MRTMP_BUILD_DIR "/viewer_test.png)\n";
}

}  // namespace
}  // namespace mrtmp::test
