#include "mrtmp/deploy/replay_page.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "scratch_dir.h"
#include "mrtmp/common/error.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/trace.h"

namespace mrtmp::deploy {
namespace {

std::string Temp(const std::string& name) {
  return test::ScratchPath("replay-" + name);
}

// A trace as the roles write it, of a scene with one object whose id would end a <script>
// element if it went into the page as it is.
std::string WriteTrace(const std::string& name, bool with_scene, bool with_world) {
  const std::string path = Temp(name);
  std::filesystem::remove(path);
  TraceWriter w(path, "world");
  Scene scene;
  scene.name = "tiny";
  SceneObject o;
  o.id = "</script><b>x";
  o.shape = Shape::Box(0.05, 0.05, 0.1);
  scene.objects.push_back(o);
  scene.targets = {o.id};
  if (with_scene) w.Write("scene", TraceScene(scene, {}));
  if (with_world) {
    w.Write(
        "world",
        {{"sim_time", 0.0},
         {"objects",
          {{{"id", o.id}, {"pose", TracePose(o.X_WO)}, {"status", "on_table"}, {"held_by", ""}}}},
         {"robots", nlohmann::json::array()}});
  }
  return path;
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ReplayPageTest, ThePageHoldsTheViewerAndTheTraceAndNeedsNoNetwork) {
#ifndef MRTMP_HAVE_VIEWER
  GTEST_SKIP() << "built with MRTMP_BUILD_VIEWER=OFF";
#endif
  const std::string trace = WriteTrace("ok.jsonl", true, true);
  const ReplayPage page = WritePage(trace, Temp("ok.html"));
  EXPECT_EQ(page.events, 2u);
  EXPECT_EQ(page.world_states, 1u);
  const std::string html = Read(page.file);
  EXPECT_EQ(html.size(), page.bytes);
  EXPECT_EQ(html.find("@MRTMP_"), std::string::npos) << "a placeholder is left";
  EXPECT_NE(html.find("\"name\":\"tiny\""), std::string::npos) << "the trace is inlined";
  EXPECT_NE(html.find("WebGLRenderer"), std::string::npos) << "three.js is inlined";
  // Nothing is fetched: no script, stylesheet or image comes from elsewhere.
  for (const char* remote : {"src=\"http", "href=\"http", "src=\"//", "import(\"http"})
    EXPECT_EQ(html.find(remote), std::string::npos) << remote;
  // Only the page's own two </script> tags (the trace, the viewer): the object's id did
  // not end the trace's element early.
  std::size_t closes = 0;
  for (std::size_t at = html.find("</script"); at != std::string::npos;
       at = html.find("</script", at + 1))
    ++closes;
  EXPECT_EQ(closes, 2u);
  EXPECT_NE(html.find("\\u003c/script>\\u003cb>x"), std::string::npos);
}

TEST(ReplayPageTest, ATraceWithoutSceneOrWorldStatesIsRefusedByName) {
  for (const auto& [name, scene, world, kind] :
       {std::tuple{"noscene.jsonl", false, true, "scene"},
        std::tuple{"noworld.jsonl", true, false, "world"}}) {
    const std::string trace = WriteTrace(name, scene, world);
    try {
      WritePage(trace, Temp("never.html"));
      FAIL() << "expected a ConfigError for " << name;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.source(), trace);
      EXPECT_EQ(e.value(), kind);
    }
  }
  EXPECT_FALSE(std::filesystem::exists(Temp("never.html"))) << "nothing half-written";
}

TEST(ReplayPageTest, AMalformedLineIsNamed) {
  const std::string trace = Temp("bad.jsonl");
  std::ofstream(trace) << "{\"t\": 1, \"source\": \"world\", \"kind\": \"scene\"}\nnot json\n";
  try {
    WritePage(trace, Temp("bad.html"));
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.source(), trace);
    EXPECT_EQ(e.field(), "line 2");
  }
}

}  // namespace
}  // namespace mrtmp::deploy
