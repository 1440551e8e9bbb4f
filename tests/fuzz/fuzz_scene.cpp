// libFuzzer target: scene YAML text (mrtmp or MoveIt format) through the parser and the
// checks a run applies. Any input must end in a Scene or a ConfigError naming the field;
// anything else (another exception, a crash, a sanitizer report) is a bug.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "mrtmp/common/error.h"
#include "mrtmp/common/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const mrtmp::Scene scene = mrtmp::ParseScene(text, "fuzz.yaml", "/nonexistent");
    (void)mrtmp::ValidateScene(scene);
    (void)mrtmp::ValidateSceneForRun(scene);
  } catch (const mrtmp::ConfigError& e) {
    // The refusal a user sees: it must say where.
    if (e.source().empty()) std::abort();
  }
  return 0;
}
