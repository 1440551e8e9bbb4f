#include "mrtmp/common/trace.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>

#include "mrtmp/common/error.h"
#include "mrtmp/common/logging.h"
#include "mrtmp/common/paths.h"

namespace mrtmp {

double TraceNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

TraceWriter::TraceWriter(const std::string& path, std::string source) : source_(std::move(source)) {
  if (path.empty()) return;
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int error = errno;
    throw ConfigError(path, "--trace", path, std::strerror(error));
  }
  // An earlier process killed in the middle of a line: end that line, so that this one's
  // first event is not glued to it.
  const off_t size = ::lseek(fd, 0, SEEK_END);
  char last = '\n';
  if (size > 0 && ::pread(fd, &last, 1, size - 1) == 1 && last != '\n') {
    if (::write(fd, "\n", 1) != 1) spdlog::warn("could not end the cut-off line of {}", path);
  }
  fd_ = fd;
}

TraceWriter::~TraceWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void TraceWriter::Write(const std::string& kind, nlohmann::json event) {
  if (!enabled()) return;
  event["t"] = TraceNow();
  event["source"] = source_;
  event["kind"] = kind;
  // Replaced, not thrown: a stray invalid UTF-8 byte in a name must not cost the event.
  std::string line = event.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  line += '\n';
  std::lock_guard<std::mutex> lock(mutex_);
  const int fd = fd_.load();
  if (fd < 0) return;
  const ssize_t n = ::write(fd, line.data(), line.size());
  if (n != static_cast<ssize_t>(line.size())) {
    spdlog::error("could not write the trace ({}); tracing stops",
                  n < 0 ? std::strerror(errno) : "a short write");
    ::close(fd);
    fd_ = -1;
  }
}

namespace {

// The event of a line, or null when the line is not one.
nlohmann::json ParseEvent(const std::string& line) {
  nlohmann::json e = nlohmann::json::parse(line, nullptr, false);
  if (!e.is_object() || !e.contains("t") || !e["t"].is_number()) return nullptr;
  return e;
}

}  // namespace

TraceMerge MergeTraces(const std::vector<std::string>& inputs, const std::string& output) {
  TraceMerge result;
  std::vector<std::pair<double, std::string>> lines;
  for (const auto& path : inputs) {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      const nlohmann::json e = ParseEvent(line);
      if (e.is_null()) {
        ++result.skipped;
        continue;
      }
      lines.emplace_back(e["t"].get<double>(), std::move(line));
    }
  }
  std::stable_sort(lines.begin(), lines.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string text;
  for (const auto& [t, line] : lines) text += line + '\n';
  WriteFileAtomically(output, text);
  result.events = lines.size();
  return result;
}

double TraceRound(double value) { return std::round(value * 1e5) / 1e5; }

nlohmann::json TraceRounded(const std::vector<double>& values) {
  nlohmann::json out = nlohmann::json::array();
  for (double v : values) out.push_back(TraceRound(v));
  return out;
}

nlohmann::json TracePose(const Pose& X) {
  const Eigen::Quaterniond q(X.rotation());
  const Eigen::Vector3d p = X.translation();
  return TraceRounded({p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()});
}

namespace {

nlohmann::json ShapeJson(const Shape& s) {
  if (s.kind == Shape::Kind::kBox)
    return {{"kind", "box"}, {"size", {s.box_size.x(), s.box_size.y(), s.box_size.z()}}};
  return {{"kind", "cylinder"}, {"radius", s.radius}, {"length", s.length}};
}

nlohmann::json GeometryJson(const LinkGeometry& g) {
  nlohmann::json j = {{"pose", TracePose(g.X_LG)}};
  switch (g.kind) {
    case LinkGeometry::Kind::kBox:
      j["kind"] = "box";
      j["size"] = {g.box_size.x(), g.box_size.y(), g.box_size.z()};
      break;
    case LinkGeometry::Kind::kCylinder:
      j["kind"] = "cylinder";
      j["radius"] = g.radius;
      j["length"] = g.length;
      break;
    case LinkGeometry::Kind::kSphere:
      j["kind"] = "sphere";
      j["radius"] = g.radius;
      break;
  }
  return j;
}

nlohmann::json ModelJson(const RobotModel& model) {
  nlohmann::json links = nlohmann::json::array();
  for (const auto& l : model.links()) {
    nlohmann::json geometry = nlohmann::json::array();
    for (const auto& g : l.collisions) geometry.push_back(GeometryJson(g));
    links.push_back(
        {{"name", l.name}, {"parent", l.parent}, {"joint", l.joint}, {"collisions", geometry}});
  }
  nlohmann::json joints = nlohmann::json::array();
  for (const auto& j : model.joints()) {
    const char* type = j.type == ModelJoint::Type::kRevolute    ? "revolute"
                       : j.type == ModelJoint::Type::kPrismatic ? "prismatic"
                                                                : "fixed";
    joints.push_back({{"name", j.name},
                      {"type", type},
                      {"parent_link", j.parent_link},
                      {"child_link", j.child_link},
                      {"pose", TracePose(j.X_PJ)},
                      {"axis", {j.axis.x(), j.axis.y(), j.axis.z()}},
                      {"q_index", j.q_index},
                      {"multiplier", j.multiplier},
                      {"offset", j.offset}});
  }
  return {{"links", links}, {"joints", joints}};
}

}  // namespace

nlohmann::json TraceScene(const Scene& scene, const std::vector<const RobotModel*>& models) {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : scene.objects) {
    objects.push_back({{"id", o.id}, {"shape", ShapeJson(o.shape)}, {"pose", TracePose(o.X_WO)}});
  }
  nlohmann::json fixtures = nlohmann::json::array();
  for (const auto& f : scene.fixtures) {
    fixtures.push_back({{"id", f.id}, {"shape", ShapeJson(f.shape)}, {"pose", TracePose(f.X_WF)}});
  }
  nlohmann::json regions = nlohmann::json::array();
  for (const auto& r : scene.safe_regions) {
    regions.push_back({{"id", r.id}, {"pose", TracePose(r.X_WS)}, {"size", {r.size_x, r.size_y}}});
  }
  nlohmann::json robots = nlohmann::json::array();
  for (std::size_t i = 0; i < scene.robots.size(); ++i) {
    const SceneRobot& r = scene.robots[i];
    nlohmann::json robot = {
        {"id", r.id}, {"base", TracePose(r.X_WB)}, {"initial_joints", r.initial_joints}};
    if (i < models.size() && models[i]) robot["model"] = ModelJson(*models[i]);
    robots.push_back(std::move(robot));
  }
  nlohmann::json tables = nlohmann::json::array();
  for (const auto& t : scene.tables) {
    tables.push_back(
        {{"id", t.id}, {"pose", TracePose(t.X_WT)}, {"size", {t.size_x, t.size_y, t.thickness}}});
  }
  return {{"scene",
           {{"name", scene.name},
            {"tables", tables},
            {"objects", objects},
            {"fixtures", fixtures},
            {"safe_regions", regions},
            {"targets", scene.targets}}},
          {"robots", robots}};
}

std::vector<nlohmann::json> ReadTrace(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw ConfigError(path, "", "", "cannot read the trace: " + std::string(std::strerror(errno)));
  std::vector<nlohmann::json> events;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    nlohmann::json e = ParseEvent(line);
    const std::string field = "line " + std::to_string(number);
    if (e.is_null()) {
      throw ConfigError(path, field, line.substr(0, 80),
                        "not a trace event (a JSON object with a numeric t)");
    }
    for (const char* key : {"source", "kind"}) {
      if (!e.contains(key) || !e[key].is_string())
        throw ConfigError(path, field + "." + key, line.substr(0, 80), "missing or not a string");
    }
    events.push_back(std::move(e));
  }
  if (events.empty()) throw ConfigError(path, "", "", "the trace has no events");
  return events;
}

}  // namespace mrtmp
