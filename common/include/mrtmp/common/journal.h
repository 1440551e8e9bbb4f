#pragma once

/// @file
/// An append-only journal of JSON records, one per line, each on disk (fdatasync) before
/// Append returns: a process killed at any moment loses no change it committed. The
/// allocator and the world keep one each in the run directory and read it back when they
/// are restarted.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mrtmp {

/// Not thread-safe: one thread appends.
class Journal {
 public:
  /// Opens `path` for appending, creating it. Throws ConfigError naming the file when it
  /// cannot.
  explicit Journal(const std::filesystem::path& path);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  /// Writes one record and waits until it is on disk. Throws std::runtime_error when the
  /// write fails (a full disk): the caller cannot go on without its journal.
  void Append(const nlohmann::json& record);

  /// What Read finds: the records, and a warning when the last line was cut off.
  struct Contents {
    std::vector<nlohmann::json> records;
    std::string warning;  ///< empty unless reading stopped at a line that does not parse
  };
  /// The records of an existing journal, in order; none when the file does not exist.
  /// Reading stops at a line that does not parse, which only the last line can be (a
  /// write cut off by a kill); the warning then says so.
  static Contents Read(const std::filesystem::path& path);

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
};

}  // namespace mrtmp
