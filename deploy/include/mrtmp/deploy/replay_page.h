#pragma once

/// @file
/// `mrtmp view`: a run's trace (common/trace.h) as one self-contained HTML page, the replay
/// viewer of deploy/viewer (three.js, bundled at build time) inlined with the trace, so the
/// page opens offline from a file.

#include <filesystem>
#include <string>

namespace mrtmp::deploy {

/// Where the viewer's bundle (viewer.js) and page template (page.html) are:
/// $MRTMP_VIEWER_DIR if set, else DataDir()/viewer when it holds a bundle (installed), else
/// the build tree's. Throws ConfigError when none holds both files.
std::filesystem::path ViewerDir();

/// What WritePage wrote.
struct ReplayPage {
  std::string file;
  std::size_t events = 0;
  std::size_t world_states = 0;
  std::size_t bytes = 0;
};

/// Writes the replay page of `trace` to `page` (atomically). The trace must parse and hold
/// a scene and at least one world state; otherwise throws ConfigError naming the trace,
/// the line or the missing kind.
ReplayPage WritePage(const std::string& trace, const std::string& page);

}  // namespace mrtmp::deploy
