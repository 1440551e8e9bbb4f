#pragma once

/// @file
/// Where mrtmp finds its data (QoS profiles, robot descriptions, scenes).

#include <filesystem>
#include <string>

namespace mrtmp {

/// The data directory: $MRTMP_DATA_DIR if set, else <prefix>/share/mrtmp next to the
/// installed executables, else the source tree's deploy/ directory.
std::filesystem::path DataDir();

/// Resolves a data reference: "mrtmp://x" is DataDir()/x, a relative path is taken
/// relative to `base_dir`, an absolute path is kept.
std::filesystem::path ResolveDataUri(const std::string& uri, const std::filesystem::path& base_dir);

/// The default participant profile file: $MRTMP_QOS_PROFILE if set, else
/// DataDir()/qos/mrtmp.xml (everything on this host).
std::filesystem::path DefaultQosProfile();

/// The default per-topic QoS file: $MRTMP_TOPIC_QOS if set, else DataDir()/qos/topics.xml.
std::filesystem::path DefaultTopicQos();

/// The directory holding the running executable.
std::filesystem::path ExecutableDir();

/// Reads a whole file; throws ConfigError naming `path` when it cannot.
std::string ReadFile(const std::filesystem::path& path);

/// Writes a file atomically (temporary file, then rename) so that readers never see
/// half of it. Throws ConfigError on failure.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& content);

}  // namespace mrtmp
