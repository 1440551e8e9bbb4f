#include "mrtmp/deploy/replay_page.h"

#include <cctype>
#include <cstdlib>

#include <fmt/format.h>

#include "mrtmp/common/error.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/trace.h"

namespace mrtmp::deploy {

namespace fs = std::filesystem;

fs::path ViewerDir() {
  const auto holds = [](const fs::path& d) {
    std::error_code ec;
    return fs::is_regular_file(d / "viewer.js", ec) && fs::is_regular_file(d / "page.html", ec);
  };
  if (const char* env = std::getenv("MRTMP_VIEWER_DIR"); env && *env) {
    if (!holds(env))
      throw ConfigError("environment", "MRTMP_VIEWER_DIR", env, "holds no viewer.js and page.html");
    return env;
  }
  for (const fs::path& d : {DataDir() / "viewer", fs::path(MRTMP_BUILD_VIEWER_DIR)}) {
    if (holds(d)) return d;
  }
  throw ConfigError("build", "viewer", MRTMP_BUILD_VIEWER_DIR,
                    "the replay viewer is not built (target mrtmp-viewer needs npm)");
}

namespace {

// JSON inside a <script> element: with every "<" written as \u003c (the same string to
// JSON.parse) no "</script" or "<!--" in a name or a reason can end or alter the element.
std::string JsonForScript(const std::string& json) {
  std::string out;
  out.reserve(json.size());
  for (char c : json) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

// The bundle: esbuild already escapes "</script" in its string literals; any left (in a
// comment) becomes "<\/script", which means the same in a JavaScript string.
std::string ScriptForScript(std::string js) {
  for (std::size_t at = 0; (at = js.find("</", at)) != std::string::npos; at += 2) {
    std::string word = js.substr(at + 2, 6);
    for (char& c : word) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (word == "script") js.replace(at, 2, "<\\/");
  }
  return js;
}

void Substitute(std::string& page, const std::string& mark, const std::string& text,
                const fs::path& from) {
  const std::size_t at = page.find(mark);
  if (at == std::string::npos)
    throw ConfigError(from.string(), "", mark, "the page template has no such placeholder");
  page.replace(at, mark.size(), text);
}

}  // namespace

ReplayPage WritePage(const std::string& trace, const std::string& page) {
  const std::vector<nlohmann::json> events = ReadTrace(trace);
  ReplayPage out;
  out.file = page;
  out.events = events.size();
  bool scene = false;
  for (const auto& e : events) {
    scene = scene || e["kind"] == "scene";
    if (e["kind"] == "world") ++out.world_states;
  }
  if (!scene) throw ConfigError(trace, "kind", "scene", "missing: the world's trace is not in it");
  if (out.world_states == 0)
    throw ConfigError(trace, "kind", "world", "missing: the trace has no world states");
  const fs::path dir = ViewerDir();
  std::string html = ReadFile(dir / "page.html");
  std::string data = "[";
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (i) data += ",\n";
    data += events[i].dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  data += "]";
  // The viewer first: the trace may be large, and nothing in it is searched again.
  Substitute(html, "@MRTMP_VIEWER@", ScriptForScript(ReadFile(dir / "viewer.js")),
             dir / "page.html");
  Substitute(html, "@MRTMP_TRACE@", JsonForScript(data), dir / "page.html");
  WriteFileAtomically(page, html);
  out.bytes = html.size();
  return out;
}

}  // namespace mrtmp::deploy
