#pragma once

// The deploy tests' scratch files: one directory per test process, removed as it exits.

#include <unistd.h>

#include <filesystem>
#include <string>

namespace mrtmp::deploy::test {

/// `name` in this process's scratch directory, made on first use.
inline std::string ScratchPath(const std::string& name) {
  struct Directory {
    std::filesystem::path path = std::filesystem::temp_directory_path() /
                                 ("mrtmp-deploy-test-" + std::to_string(::getpid()));
    Directory() { std::filesystem::create_directories(path); }
    ~Directory() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Directory directory;
  return (directory.path / name).string();
}

}  // namespace mrtmp::deploy::test
