// The scene model's geometry and its validation.
#include "mrtmp/common/scene.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/robot_description.h"

namespace mrtmp {

Shape Shape::Box(double x, double y, double z) {
  Shape s;
  s.kind = Kind::kBox;
  s.box_size = {x, y, z};
  return s;
}

Shape Shape::Cylinder(double radius, double length) {
  Shape s;
  s.kind = Kind::kCylinder;
  s.radius = radius;
  s.length = length;
  return s;
}

const char* ShapeKindName(Shape::Kind kind) {
  return kind == Shape::Kind::kBox ? "box" : "cylinder";
}

const char* ObjectStatusName(ObjectStatus status) {
  switch (status) {
    case ObjectStatus::kOnTable:
      return "on_table";
    case ObjectStatus::kHeld:
      return "held";
    case ObjectStatus::kInSafeRegion:
      return "in_safe_region";
    case ObjectStatus::kFallen:
      return "fallen";
  }
  return "unknown";
}

const SceneObject* Scene::FindObject(const std::string& id) const {
  for (const auto& o : objects) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

const SceneRobot* Scene::FindRobot(const std::string& id) const {
  for (const auto& r : robots) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

const Table* Scene::TableUnder(const Eigen::Vector2d& p_W) const {
  for (const auto& t : tables) {
    if (PointInConvexPolygon(TableFootprint(t), p_W)) return &t;
  }
  return nullptr;
}

const Table& Scene::NearestTable(const Eigen::Vector2d& p_W) const {
  if (tables.empty()) throw std::logic_error("scene '" + name + "' has no table");
  const Table* best = nullptr;
  double best_d = 0;
  for (const auto& t : tables) {
    // Distance to the rectangle, in the table's frame.
    const Eigen::Vector3d p_T = t.X_WT.inverse() * Eigen::Vector3d(p_W.x(), p_W.y(), 0);
    const double dx = std::max(0.0, std::abs(p_T.x()) - t.size_x / 2);
    const double dy = std::max(0.0, std::abs(p_T.y()) - t.size_y / 2);
    const double d = std::hypot(dx, dy);
    if (!best || d < best_d) {
      best = &t;
      best_d = d;
    }
  }
  return *best;
}

const std::string& Scene::CellOf(const SceneRobot& robot) const {
  return NearestTable(robot.X_WB.translation().head<2>()).id;
}

double Scene::TableTop() const {
  if (tables.empty()) throw std::logic_error("scene '" + name + "' has no table");
  return tables.front().X_WT.translation().z();
}

namespace {

// Points on the surface of a shape (exact for boxes, a fine polygon for cylinders), in W.
std::vector<Eigen::Vector3d> SurfacePoints(const Shape& shape, const Pose& X_WO) {
  std::vector<Eigen::Vector3d> pts;
  if (shape.kind == Shape::Kind::kBox) {
    const Eigen::Vector3d h = shape.box_size / 2;
    for (int i = 0; i < 8; ++i) {
      pts.push_back(X_WO * Eigen::Vector3d((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                                           (i & 4) ? h.z() : -h.z()));
    }
  } else {
    // Both rims, as polygons that contain them.
    for (const auto& c : CircleFootprint({0, 0}, shape.radius, 32)) {
      for (double z : {-shape.length / 2, shape.length / 2}) {
        pts.push_back(X_WO * Eigen::Vector3d(c.x(), c.y(), z));
      }
    }
  }
  return pts;
}

}  // namespace

double LowestPoint(const Shape& shape, const Pose& X_WO) {
  const Eigen::Vector3d z_axis = X_WO.rotation().col(2);
  if (shape.kind == Shape::Kind::kCylinder) {
    // Exact: the rim point furthest down.
    const double horizontal = std::sqrt(std::max(0.0, 1 - z_axis.z() * z_axis.z()));
    return X_WO.translation().z() - std::abs(z_axis.z()) * shape.length / 2 -
           horizontal * shape.radius;
  }
  double lo = std::numeric_limits<double>::infinity();
  for (const auto& p : SurfacePoints(shape, X_WO)) lo = std::min(lo, p.z());
  return lo;
}

double HighestPoint(const Shape& shape, const Pose& X_WO) {
  return 2 * X_WO.translation().z() - LowestPoint(shape, X_WO);
}

bool ShapesOverlap(const Shape& a, const Pose& X_WA, const Shape& b, const Pose& X_WB,
                   double tolerance) {
  if (HighestPoint(a, X_WA) - tolerance <= LowestPoint(b, X_WB) ||
      HighestPoint(b, X_WB) - tolerance <= LowestPoint(a, X_WA))
    return false;
  return ConvexPolygonsOverlap(Footprint(a, X_WA), Footprint(b, X_WB), tolerance);
}

Polygon2 Footprint(const Shape& shape, const Pose& X_WO) {
  std::vector<Eigen::Vector2d> xy;
  for (const auto& p : SurfacePoints(shape, X_WO)) xy.push_back(p.head<2>());
  return ConvexHull(std::move(xy));
}

Polygon2 TableFootprint(const Table& table) {
  return RectangleFootprint(table.X_WT, table.size_x / 2, table.size_y / 2);
}

SceneError::SceneError(std::vector<ConfigError> problems)
    : ConfigError(problems.empty() ? std::string() : problems.front().source(),
                  problems.empty() ? std::string() : problems.front().field(),
                  problems.empty() ? std::string() : problems.front().value(),
                  [&] {
                    std::string text =
                        problems.empty() ? "invalid scene" : problems.front().problem();
                    for (std::size_t i = 1; i < problems.size(); ++i) {
                      text += std::string("\n  ") + problems[i].what();
                    }
                    return text;
                  }()),
      problems_(std::move(problems)) {}

namespace {

std::string Num(double v) { return fmt::format("{:.6g}", v); }

// "[a, b, c]" as scene files write lists.
std::string Nums(std::initializer_list<double> values) {
  std::string text;
  for (double v : values) text += (text.empty() ? "" : ", ") + Num(v);
  return fmt::format("[{}]", text);
}

bool PoseFinite(const Pose& X) { return X.matrix().allFinite(); }

// Validation of one scene, accumulating problems.
class Validator {
 public:
  Validator(const Scene& scene, const ValidationOptions& options)
      : scene_(scene), options_(options) {}

  std::vector<ConfigError> Run() {
    // Names travel in bounded strings (idl/world.idl); longer ones would be cut.
    if (scene_.name.size() > 127) Add("name", scene_.name, "longer than 127 characters");
    CheckTables();
    CheckIds();
    for (const auto& o : scene_.objects) CheckObject(o);
    for (const auto& f : scene_.fixtures) {
      if (!CheckShape(f.shape, Named(f.origin, f.id), f.X_WF)) bad_.insert(f.id);
    }
    CheckOverlaps();
    CheckTargets();
    for (const auto& r : scene_.robots) CheckRobot(r);
    CheckSafeRegions();
    return std::move(problems_);
  }

 private:
  void Add(const std::string& field, const std::string& value, const std::string& problem) {
    problems_.emplace_back(scene_.source, field, value, problem);
  }

  static std::string Named(const Origin& origin, const std::string& id) {
    return origin.field.empty() ? "'" + id + "'" : origin.field + " ('" + id + "')";
  }

  void CheckTables() {
    if (scene_.tables.empty()) {
      Add("tables", "[]", "a scene needs a table");
      return;
    }
    for (const auto& t : scene_.tables) CheckTable(t);
    const Table& first = scene_.tables.front();
    for (std::size_t i = 0; i < scene_.tables.size(); ++i) {
      const Table& t = scene_.tables[i];
      const std::string f = TableField(t);
      if (!PoseFinite(t.X_WT)) continue;
      // The world's physics has one support plane (simulation.h).
      if (i > 0 && PoseFinite(first.X_WT) &&
          std::abs(t.X_WT.translation().z() - first.X_WT.translation().z()) > 1e-3) {
        Add(f + ".pose.position", Num(t.X_WT.translation().z()),
            fmt::format("every table top must be at the height of table '{}' ({})", first.id,
                        Num(first.X_WT.translation().z())));
      }
      for (std::size_t j = 0; j < i; ++j) {
        const Table& u = scene_.tables[j];
        if (PoseFinite(u.X_WT) &&
            ConvexPolygonsOverlap(TableFootprint(t), TableFootprint(u), 1e-6)) {
          Add(f + ".pose.position", "", "overlaps table '" + u.id + "'");
        }
      }
    }
  }

  static std::string TableField(const Table& t) {
    return t.origin.field.empty() ? "table" : t.origin.field;
  }

  void CheckTable(const Table& t) {
    const std::string f = TableField(t);
    if (!PoseFinite(t.X_WT)) Add(f + ".pose", "", "must be finite");
    if (!(t.size_x > 0) || !(t.size_y > 0) || !std::isfinite(t.size_x) ||
        !std::isfinite(t.size_y)) {
      Add(f + ".size", Nums({t.size_x, t.size_y}), "must be positive");
    }
    if (!(t.thickness > 0) || !std::isfinite(t.thickness)) {
      Add(f + ".thickness", Num(t.thickness), "must be positive");
    }
    if (PoseFinite(t.X_WT) && TiltOf(t.X_WT.rotation()) > 1e-6) {
      Add(f + ".pose", "", "the table must be level (z up); only a yaw is allowed");
    }
  }

  void CheckId(const std::string& id, const std::string& field, std::set<std::string>& seen,
               const std::string& kind) {
    if (id.empty()) {
      Add(field + ".id", "\"\"", "must not be empty");
      return;
    }
    // Ids travel as DDS string<64>: longer ones would be cut silently.
    if (id.size() > 63) Add(field + ".id", id, "longer than 63 characters");
    if (id.find_first_of(" \t\n\r,") != std::string::npos) {
      Add(field + ".id", id, "must not contain spaces or commas");
    }
    if (!seen.insert(id).second) Add(field + ".id", id, "duplicate " + kind + " id");
  }

  void CheckIds() {
    std::set<std::string> bodies, robots, regions;
    const auto plain = [](const std::string& id) {
      return std::all_of(id.begin(), id.end(), [](unsigned char c) {
        return std::isalnum(c) || c == '_' || c == '-' || c == '.';
      });
    };
    for (const auto& t : scene_.tables) {
      CheckId(t.id, TableField(t), bodies, "table/object/fixture");
      // With several tables, a table id names its work cell's DDS partition of the world's
      // states ("world/<cell>").
      if (scene_.tables.size() > 1 && !t.id.empty() && !plain(t.id)) {
        Add(TableField(t) + ".id", t.id,
            "the ids of several tables take only letters, digits, '_', '-' and '.'");
      }
    }
    for (const auto& o : scene_.objects) CheckId(o.id, o.origin.field, bodies, "object/fixture");
    for (const auto& f : scene_.fixtures) CheckId(f.id, f.origin.field, bodies, "object/fixture");
    for (const auto& r : scene_.robots) {
      CheckId(r.id, r.origin.field, robots, "robot");
      // A robot id names its agent's DDS partition and certificate (deploy/security).
      if (!r.id.empty() && !plain(r.id)) {
        Add(r.origin.field + ".id", r.id, "robot ids take only letters, digits, '_', '-' and '.'");
      }
    }
    for (const auto& s : scene_.safe_regions) CheckId(s.id, s.origin.field, regions, "safe region");
  }

  bool CheckShape(const Shape& s, const std::string& field, const Pose& X) {
    bool ok = true;
    if (!PoseFinite(X)) {
      Add(field + ".pose", "", "must be finite");
      ok = false;
    }
    if (s.kind == Shape::Kind::kBox) {
      if (!s.box_size.allFinite() || (s.box_size.array() <= 0).any()) {
        Add(field + ".size", Nums({s.box_size.x(), s.box_size.y(), s.box_size.z()}),
            "box sides must be positive");
        ok = false;
      }
    } else {
      if (!(s.radius > 0) || !std::isfinite(s.radius)) {
        Add(field + ".radius", Num(s.radius), "must be positive");
        ok = false;
      }
      if (!(s.length > 0) || !std::isfinite(s.length)) {
        Add(field + ".height", Num(s.length), "must be positive");
        ok = false;
      }
    }
    return ok;
  }

  // An object rests on the table top or on a safe region's surface.
  void CheckObject(const SceneObject& o) {
    const std::string field = Named(o.origin, o.id);
    if (!CheckShape(o.shape, field, o.X_WO)) {
      bad_.insert(o.id);
      return;
    }
    if (!(o.mass > 0) || !std::isfinite(o.mass))
      Add(field + ".mass", Num(o.mass), "must be positive");
    const Polygon2 footprint = Footprint(o.shape, o.X_WO);
    const double bottom = LowestPoint(o.shape, o.X_WO);

    struct Support {
      std::string name;
      Polygon2 outline;
      double z;
    };
    std::vector<Support> supports;
    for (const auto& t : scene_.tables) {
      supports.push_back({scene_.tables.size() == 1 ? "the table" : "table '" + t.id + "'",
                          TableFootprint(t), t.X_WT.translation().z()});
    }
    for (const auto& s : scene_.safe_regions) {
      supports.push_back({"safe region '" + s.id + "'",
                          RectangleFootprint(s.X_WS, s.size_x / 2, s.size_y / 2),
                          s.X_WS.translation().z()});
    }
    const Support* over = nullptr;
    for (const auto& s : supports) {
      const bool inside = std::all_of(footprint.begin(), footprint.end(), [&](const auto& p) {
        return PointInConvexPolygon(s.outline, p);
      });
      if (inside) {
        over = &s;
        break;
      }
    }
    const Eigen::Vector3d& p = o.X_WO.translation();
    const std::string where = Nums({p.x(), p.y(), p.z()});
    if (!over) {
      Add(field + ".pose.position", where,
          "object is off the table (its footprint is not wholly on the table or a safe region)");
      return;
    }
    const double gap = bottom - over->z;
    if (gap > options_.support_tolerance) {
      Add(field + ".pose.position", where,
          fmt::format("object floats {:.4f} m above {} (its bottom must be at z = {:.4f})", gap,
                      over->name, over->z));
    } else if (gap < -options_.support_tolerance) {
      Add(field + ".pose.position", where,
          fmt::format("object sinks {:.4f} m into {} (its bottom must be at z = {:.4f})", -gap,
                      over->name, over->z));
    }
  }

  void CheckOverlaps() {
    struct Body {
      std::string id;
      std::string field;
      Polygon2 footprint;
      double lo, hi;
      Eigen::AlignedBox2d box;
    };
    std::vector<Body> bodies;
    auto add = [&](const std::string& id, const Origin& origin, const Shape& s, const Pose& X) {
      if (bad_.count(id) || !PoseFinite(X)) return;
      Body b{id, Named(origin, id), Footprint(s, X), LowestPoint(s, X), HighestPoint(s, X), {}};
      for (const auto& p : b.footprint) b.box.extend(p);
      bodies.push_back(std::move(b));
    };
    for (const auto& o : scene_.objects) add(o.id, o.origin, o.shape, o.X_WO);
    const std::size_t num_objects = bodies.size();
    for (const auto& f : scene_.fixtures) add(f.id, f.origin, f.shape, f.X_WF);
    const double tol = options_.overlap_tolerance;
    for (std::size_t i = 0; i < num_objects; ++i) {
      for (std::size_t j = i + 1; j < bodies.size(); ++j) {
        const Body& a = bodies[i];
        const Body& b = bodies[j];
        if (a.hi - tol <= b.lo || b.hi - tol <= a.lo) continue;
        if (!a.box.intersects(b.box)) continue;
        if (ConvexPolygonsOverlap(a.footprint, b.footprint, tol)) {
          Add(a.field, "",
              (j < num_objects ? "overlaps object '" : "overlaps fixture '") + b.id + "'");
        }
      }
    }
  }

  void CheckTargets() {
    std::set<std::string> seen;
    for (std::size_t i = 0; i < scene_.targets.size(); ++i) {
      const std::string& t = scene_.targets[i];
      const std::string field = "targets[" + std::to_string(i) + "]";
      if (!scene_.FindObject(t)) {
        Add(field, t, "unknown target id (no object has it)");
      } else if (!seen.insert(t).second) {
        Add(field, t, "duplicate target");
      }
    }
  }

  void CheckRobot(const SceneRobot& r) {
    const std::string field = Named(r.origin, r.id);
    if (!PoseFinite(r.X_WB)) Add(field + ".base", "", "must be finite");
    if (r.description.empty()) {
      Add(field + ".description", "\"\"", "missing robot description");
      return;
    }
    if (r.description.size() > 255) {
      Add(field + ".description", r.description, "longer than 255 characters");
    }
    const std::string path =
        r.description_path.empty() ? r.description : r.description_path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      Add(field + ".description", r.description, "robot description file not found: " + path);
      return;
    }
    const RobotDescription* description = nullptr;
    try {
      auto it = descriptions_.find(path);
      if (it == descriptions_.end())
        it = descriptions_.emplace(path, LoadRobotDescription(path)).first;
      description = &it->second;
    } catch (const ConfigError& e) {
      Add(field + ".description", r.description,
          std::string("unreadable robot description: ") + e.what());
      return;
    }
    const auto& joints = description->joints;
    if (r.initial_joints.size() != joints.size()) {
      Add(field + ".initial_joints", std::to_string(r.initial_joints.size()) + " values",
          fmt::format("the robot description has {} actuated joints", joints.size()));
      return;
    }
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const double q = r.initial_joints[i];
      if (!std::isfinite(q)) {
        Add(fmt::format("{}.initial_joints[{}]", field, i), Num(q), "must be finite");
      } else if (q < joints[i].lower - 1e-9 || q > joints[i].upper + 1e-9) {
        Add(fmt::format("{}.initial_joints[{}]", field, i), Num(q),
            fmt::format("outside the limits [{}, {}] of joint '{}'", Num(joints[i].lower),
                        Num(joints[i].upper), joints[i].name));
      }
    }
  }

  void CheckSafeRegions() {
    std::vector<Polygon2> outlines;
    for (const auto& s : scene_.safe_regions) {
      const std::string field = Named(s.origin, s.id);
      if (!PoseFinite(s.X_WS)) Add(field + ".pose", "", "must be finite");
      if (!(s.size_x > 0) || !(s.size_y > 0) || !std::isfinite(s.size_x) ||
          !std::isfinite(s.size_y)) {
        Add(field + ".size", Nums({s.size_x, s.size_y}), "must be positive");
        outlines.emplace_back();
        continue;
      }
      if (PoseFinite(s.X_WS) && TiltOf(s.X_WS.rotation()) > 1e-6) {
        Add(field + ".pose", "", "a safe region must be level (z up); only a yaw is allowed");
      }
      outlines.push_back(RectangleFootprint(s.X_WS, s.size_x / 2, s.size_y / 2));
      for (std::size_t j = 0; j + 1 < outlines.size(); ++j) {
        if (ConvexPolygonsOverlap(outlines[j], outlines.back(), 1e-6)) {
          Add(field, "", "overlaps safe region '" + scene_.safe_regions[j].id + "'");
        }
      }
    }
  }

  const Scene& scene_;
  ValidationOptions options_;
  std::vector<ConfigError> problems_;
  std::set<std::string> bad_;
  std::map<std::string, RobotDescription> descriptions_;
};

}  // namespace

std::vector<ConfigError> ValidateScene(const Scene& scene, const ValidationOptions& options) {
  return Validator(scene, options).Run();
}

std::vector<ConfigError> ValidateSceneForRun(const Scene& scene) {
  std::vector<ConfigError> out;
  if (scene.robots.empty())
    out.emplace_back(scene.source, "robots", "[]", "a run needs at least one robot");
  if (scene.targets.empty()) {
    out.emplace_back(scene.source, "targets", "[]",
                     "a run needs at least one target (give --targets or --num-targets)");
  }
  if (scene.safe_regions.empty()) {
    out.emplace_back(scene.source, "safe_regions", "[]",
                     "a run needs at least one safe region to put removed objects in");
  }
  return out;
}

void SetTargets(Scene& scene, const std::vector<std::string>& ids, const std::string& source) {
  std::set<std::string> seen;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const std::string field = "targets[" + std::to_string(i) + "]";
    if (!scene.FindObject(ids[i])) {
      throw ConfigError(source, field, ids[i],
                        "no object of scene '" + scene.name + "' has this id");
    }
    if (!seen.insert(ids[i]).second) throw ConfigError(source, field, ids[i], "duplicate target");
  }
  scene.targets = ids;
}

std::vector<Eigen::Vector3d> SafeSlots(const SafeRegion& region, double spacing) {
  std::vector<Eigen::Vector3d> out;
  const int nx = std::max(1, static_cast<int>(std::floor(region.size_x / spacing)));
  const int ny = std::max(1, static_cast<int>(std::floor(region.size_y / spacing)));
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      // The grid centred on the region.
      const Eigen::Vector3d local(spacing * (i + 0.5 - nx / 2.0), spacing * (j + 0.5 - ny / 2.0),
                                  0);
      out.push_back(region.X_WS * local);
    }
  }
  return out;
}

int SafeSlotAt(const SafeRegion& region, const Eigen::Vector3d& p_W, double spacing) {
  const int nx = std::max(1, static_cast<int>(std::floor(region.size_x / spacing)));
  const int ny = std::max(1, static_cast<int>(std::floor(region.size_y / spacing)));
  const Eigen::Vector3d p = region.X_WS.inverse() * p_W;
  const int i = static_cast<int>(std::floor(p.x() / spacing + nx / 2.0));
  const int j = static_cast<int>(std::floor(p.y() / spacing + ny / 2.0));
  if (i < 0 || i >= nx || j < 0 || j >= ny) return -1;
  return j * nx + i;
}

std::string SafeSlotId(const SafeRegion& region, std::size_t index) {
  return region.id + "/" + std::to_string(index);
}

}  // namespace mrtmp
