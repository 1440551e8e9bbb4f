#include "mrtmp/common/journal.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "mrtmp/common/error.h"

namespace mrtmp {

Journal::Journal(const std::filesystem::path& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "a");
  if (!file_) {
    throw ConfigError(path.string(), "", "",
                      fmt::format("cannot open the journal: {}", std::strerror(errno)));
  }
}

Journal::~Journal() {
  if (file_) std::fclose(file_);
}

void Journal::Append(const nlohmann::json& record) {
  const std::string line = record.dump() + "\n";
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0 ||
      ::fdatasync(::fileno(file_)) != 0) {
    throw std::runtime_error(
        fmt::format("{}: cannot write the journal: {}", path_.string(), std::strerror(errno)));
  }
}

std::vector<nlohmann::json> Journal::Read(const std::filesystem::path& path, std::string* warning) {
  std::vector<nlohmann::json> out;
  std::ifstream in(path);
  if (!in) return out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    try {
      out.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception&) {
      if (warning)
        *warning =
            fmt::format("{}: line {} is cut off; the journal ends before it", path.string(), n);
      break;
    }
  }
  return out;
}

}  // namespace mrtmp
