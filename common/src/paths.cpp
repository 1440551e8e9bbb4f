#include "mrtmp/common/paths.h"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "mrtmp/common/error.h"

#ifndef MRTMP_SOURCE_DATA_DIR
#error "MRTMP_SOURCE_DATA_DIR must be defined by the build"
#endif

namespace mrtmp {

namespace fs = std::filesystem;

fs::path ExecutableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : exe.parent_path();
}

fs::path DataDir() {
  if (const char* env = std::getenv("MRTMP_DATA_DIR"); env && *env) return fs::path(env);
  const fs::path installed = ExecutableDir().parent_path() / "share" / "mrtmp";
  std::error_code ec;
  if (fs::is_directory(installed, ec)) return installed;
  return fs::path(MRTMP_SOURCE_DATA_DIR);
}

fs::path ResolveDataUri(const std::string& uri, const fs::path& base_dir) {
  static const std::string kScheme = "mrtmp://";
  if (uri.rfind(kScheme, 0) == 0) return DataDir() / uri.substr(kScheme.size());
  const fs::path p(uri);
  if (p.is_absolute() || base_dir.empty()) return p;
  return base_dir / p;
}

fs::path DefaultQosProfile() {
  if (const char* env = std::getenv("MRTMP_QOS_PROFILE"); env && *env) return fs::path(env);
  return DataDir() / "qos" / "mrtmp.xml";
}

fs::path DefaultTopicQos() {
  if (const char* env = std::getenv("MRTMP_TOPIC_QOS"); env && *env) return fs::path(env);
  return DataDir() / "qos" / "topics.xml";
}

std::string ReadFile(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw ConfigError(path.string(), "", "", "is a directory, expected a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError(path.string(), "", "", std::string("cannot open: ") + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(path.string(), "", "", "read error");
  return text.str();
}

void WriteFileAtomically(const fs::path& path, const std::string& content) {
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw ConfigError(path.string(), "", "",
                        std::string("cannot write: ") + std::strerror(errno));
    }
    out << content;
    out.flush();
    if (!out) {
      out.close();
      std::error_code ec;
      fs::remove(tmp, ec);  // no half-written file left beside it
      throw ConfigError(path.string(), "", "", "write error");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw ConfigError(path.string(), "", "", "cannot rename into place: " + ec.message());
  }
}

}  // namespace mrtmp
