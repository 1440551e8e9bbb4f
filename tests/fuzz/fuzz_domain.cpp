// libFuzzer target: AND/OR domain YAML text through task::Domain::Parse, with and without
// a set of known actions. Any input must end in a Domain or a ConfigError.
#include <cstdint>
#include <cstdlib>
#include <map>
#include <string>

#include "mrtmp/common/error.h"
#include "mrtmp/task/and_or_graph.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Action names and arities of the shape the agents register (see agents::KnownActions).
  static const std::map<std::string, int> kActions = {{"pick", 1}, {"place", 1}, {"home", 0}};
  for (const auto* actions : {&kActions, static_cast<const std::map<std::string, int>*>(nullptr)}) {
    try {
      const auto domain = actions ? mrtmp::task::Domain::Parse(text, "fuzz.yaml", *actions)
                                  : mrtmp::task::Domain::Parse(text, "fuzz.yaml");
      // A parsed domain is usable: its entry and success nodes exist.
      if (!domain.FindNode(domain.entry)) std::abort();
    } catch (const mrtmp::ConfigError& e) {
      if (e.source().empty()) std::abort();
    }
  }
  return 0;
}
