#include "mrtmp/common/journal.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include <fmt/format.h>

#include "mrtmp/common/error.h"

namespace mrtmp {

Journal::Journal(const std::filesystem::path& path) : path_(path) {
  // A record cut off by a kill would swallow the next one: the file ends at its last
  // complete line.
  {
    std::ifstream in(path, std::ios::binary);
    if (in) {
      const std::string text((std::istreambuf_iterator<char>(in)), {});
      const auto end = text.rfind('\n');
      const std::size_t keep = end == std::string::npos ? 0 : end + 1;
      if (keep != text.size()) {
        std::error_code ec;
        std::filesystem::resize_file(path, keep, ec);
        if (ec)
          throw ConfigError(path.string(), "", "", "cannot cut off its last line: " + ec.message());
      }
    }
  }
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

Journal::Contents Journal::Read(const std::filesystem::path& path) {
  Contents out;
  std::ifstream in(path);
  if (!in) return out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    try {
      out.records.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception&) {
      out.warning =
          fmt::format("{}: line {} is cut off; the journal ends before it", path.string(), n);
      break;
    }
  }
  return out;
}

}  // namespace mrtmp
