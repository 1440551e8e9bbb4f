// Reading and writing scene files: the mrtmp scene YAML and MoveIt PlanningScene YAML.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/robot_description.h"
#include "mrtmp/common/scene.h"
#include "mrtmp/common/yaml_field.h"

namespace mrtmp {

namespace fs = std::filesystem;

namespace {

constexpr int kFormatVersion = 1;

// pose: {position: [x, y, z], rpy: [r, p, y] | yaw: a | quaternion_xyzw: [x, y, z, w]}
Pose ParsePose(const YamlField& f) {
  f.RejectUnknownKeys({"position", "rpy", "yaw", "quaternion_xyzw"});
  const auto p = f["position"].AsDoubles(3);
  const Eigen::Vector3d position(p[0], p[1], p[2]);
  const int given = f.Has("rpy") + f.Has("yaw") + f.Has("quaternion_xyzw");
  if (given > 1) f.Fail("give one of rpy, yaw or quaternion_xyzw, not several");
  if (f.Has("rpy")) {
    const auto r = f["rpy"].AsDoubles(3);
    return MakePose(position, r[0], r[1], r[2]);
  }
  if (f.Has("yaw")) return MakePose(position, 0, 0, f["yaw"].AsDouble());
  if (f.Has("quaternion_xyzw")) {
    const auto q = f["quaternion_xyzw"].AsDoubles(4);
    const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
    if (std::abs(quat.norm() - 1) > 1e-3) f["quaternion_xyzw"].Fail("must be a unit quaternion");
    return MakePose(position, quat);
  }
  return MakePose(position, 0, 0, 0);
}

// shape: box + size: [x, y, z], or cylinder + radius + height.
Shape ParseShape(const YamlField& f) {
  const std::string kind = f["shape"].AsString();
  const auto refuse = [&](std::initializer_list<const char*> fields) {
    for (const char* name : fields) {
      if (f.Has(name)) f[name].Fail("not a field of a " + kind + " (remove it)");
    }
  };
  if (kind == "box") refuse({"radius", "height"});
  if (kind == "cylinder") refuse({"size"});
  if (kind == "box") {
    const auto s = f["size"].AsDoubles(3);
    for (int i = 0; i < 3; ++i) {
      if (!(s[i] > 0)) f["size"][i].Fail("box sides must be positive");
    }
    return Shape::Box(s[0], s[1], s[2]);
  }
  if (kind == "cylinder")
    return Shape::Cylinder(f["radius"].AsPositive(), f["height"].AsPositive());
  f["shape"].Fail("unknown shape (expected box or cylinder)");
}

Scene ParseMrtmpScene(const YamlField& root, const fs::path& base_dir) {
  root.RejectUnknownKeys({"mrtmp_scene", "name", "table", "tables", "objects", "fixtures", "robots",
                          "safe_regions", "targets"});
  const long long version = root["mrtmp_scene"].AsInt();
  if (version != kFormatVersion) {
    root["mrtmp_scene"].Fail("unsupported scene format version (this build reads " +
                             std::to_string(kFormatVersion) + ")");
  }
  Scene scene;
  scene.source = root.source();
  scene.name = root.Has("name") ? root["name"].AsString() : fs::path(root.source()).stem().string();

  // One table ("table", its id optional) or several work cells ("tables", ids required).
  const auto parse_table = [](const YamlField& t, bool id_required) {
    t.RejectUnknownKeys({"id", "pose", "size", "thickness"});
    Table table;
    if (id_required || t.Has("id")) table.id = t["id"].AsString();
    table.X_WT = ParsePose(t["pose"]);
    const auto ts = t["size"].AsDoubles(2);
    table.size_x = ts[0];
    table.size_y = ts[1];
    if (!(ts[0] > 0) || !(ts[1] > 0)) t["size"].Fail("table sides must be positive");
    table.thickness = t.Has("thickness") ? t["thickness"].AsPositive() : 0.05;
    table.origin.field = t.path();
    return table;
  };
  if (root.Has("table") && root.Has("tables")) {
    root["tables"].Fail("give either 'table' (one) or 'tables' (work cells), not both");
  }
  scene.tables.clear();
  if (root.Has("tables")) {
    for (const auto& t : root["tables"].Elements()) scene.tables.push_back(parse_table(t, true));
    if (scene.tables.empty()) root["tables"].Fail("needs at least one table");
  } else {
    scene.tables.push_back(parse_table(root["table"], false));
  }

  if (root.Has("objects")) {
    for (const auto& f : root["objects"].Elements()) {
      f.RejectUnknownKeys({"id", "shape", "size", "radius", "height", "mass", "pose"});
      SceneObject o;
      o.id = f["id"].AsString();
      o.shape = ParseShape(f);
      o.X_WO = ParsePose(f["pose"]);
      o.mass = f.Has("mass") ? f["mass"].AsPositive() : 0.2;
      o.origin.field = f.path();
      scene.objects.push_back(std::move(o));
    }
  }
  if (root.Has("fixtures")) {
    for (const auto& f : root["fixtures"].Elements()) {
      f.RejectUnknownKeys({"id", "shape", "size", "radius", "height", "pose"});
      Fixture x;
      x.id = f["id"].AsString();
      x.shape = ParseShape(f);
      x.X_WF = ParsePose(f["pose"]);
      x.origin.field = f.path();
      scene.fixtures.push_back(std::move(x));
    }
  }
  if (root.Has("robots")) {
    for (const auto& f : root["robots"].Elements()) {
      f.RejectUnknownKeys({"id", "description", "base", "initial_joints"});
      SceneRobot r;
      r.id = f["id"].AsString();
      r.description = f["description"].AsString();
      r.description_path = ResolveDataUri(r.description, base_dir);
      r.X_WB = ParsePose(f["base"]);
      r.initial_joints = f["initial_joints"].AsDoubles();
      r.origin.field = f.path();
      scene.robots.push_back(std::move(r));
    }
  }
  if (root.Has("safe_regions")) {
    for (const auto& f : root["safe_regions"].Elements()) {
      f.RejectUnknownKeys({"id", "pose", "size"});
      SafeRegion s;
      s.id = f["id"].AsString();
      s.X_WS = ParsePose(f["pose"]);
      const auto size = f["size"].AsDoubles(2);
      s.size_x = size[0];
      s.size_y = size[1];
      s.origin.field = f.path();
      scene.safe_regions.push_back(std::move(s));
    }
  }
  if (root.Has("targets")) scene.targets = root["targets"].AsStrings();
  return scene;
}

// ---- MoveIt PlanningScene import ------------------------------------------------------

struct Primitive {
  std::string id;
  std::string field;
  Shape shape;
  Pose X_WP;
};

// A MoveIt quaternion [x, y, z, w]; any non-zero one (MoveIt normalises).
Eigen::Quaterniond ParseMoveItQuaternion(const YamlField& f) {
  const auto q = f.AsDoubles(4);
  const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
  if (quat.norm() < 1e-9) f.Fail("quaternion must not be zero");
  return quat;
}

Pose ParseMoveItPose(const YamlField& f) {
  const auto p = f["position"].AsDoubles(3);
  return MakePose({p[0], p[1], p[2]}, ParseMoveItQuaternion(f["orientation"]));
}

std::vector<Primitive> ParseCollisionObjects(const YamlField& world,
                                             const std::function<void(const std::string&)>& warn) {
  std::vector<Primitive> out;
  for (const auto& obj : world["collision_objects"].Elements()) {
    const std::string id = obj["id"].AsString();
    // Newer MoveIt adds an object pose that the primitive poses are relative to.
    const Pose X_WObj = obj.Has("pose") ? ParseMoveItPose(obj["pose"]) : Pose::Identity();
    for (const char* other : {"meshes", "planes"}) {
      if (obj.Has(other) && obj[other].size() > 0) {
        warn(fmt::format("{}.{} ('{}'): not imported (mrtmp scenes hold boxes and cylinders)",
                         obj.path(), other, id));
      }
    }
    if (!obj.Has("primitives")) continue;
    const auto prims = obj["primitives"].Elements();
    const auto poses = obj["primitive_poses"].Elements();
    if (poses.size() != prims.size()) {
      obj["primitive_poses"].Fail(
          fmt::format("{} poses for {} primitives", poses.size(), prims.size()));
    }
    for (std::size_t k = 0; k < prims.size(); ++k) {
      const YamlField& prim = prims[k];
      const std::string type = prim["type"].AsString();
      Primitive p;
      p.id = prims.size() == 1 ? id : fmt::format("{}_{}", id, k);
      p.field = prim.path();
      if (type == "box") {
        const auto d = prim["dimensions"].AsDoubles(3);
        p.shape = Shape::Box(d[0], d[1], d[2]);
      } else if (type == "cylinder") {
        const auto d = prim["dimensions"].AsDoubles(2);  // [height, radius]
        p.shape = Shape::Cylinder(d[1], d[0]);
      } else {
        prim["type"].Fail("unsupported primitive (mrtmp scenes hold boxes and cylinders)");
      }
      p.X_WP = X_WObj * ParseMoveItPose(poses[k]);
      out.push_back(std::move(p));
    }
  }
  return out;
}

Scene ParseMoveItScene(const YamlField& root, const SceneLoadOptions& options,
                       std::vector<std::string>* warnings) {
  auto warn = [&](const std::string& w) {
    if (warnings) warnings->push_back(root.source() + ": " + w);
  };
  Scene scene;
  scene.source = root.source();
  scene.name = root.Has("name") && !root["name"].AsString().empty()
                   ? root["name"].AsString()
                   : fs::path(root.source()).stem().string();
  std::vector<Primitive> prims = ParseCollisionObjects(root["world"], warn);

  // The table: a level box named table_top or table, else the level box of largest top area.
  auto level_box = [](const Primitive& p) {
    return p.shape.kind == Shape::Kind::kBox && TiltOf(p.X_WP.rotation()) < 1e-6;
  };
  int table = -1;
  for (std::size_t i = 0; i < prims.size(); ++i) {
    if ((prims[i].id == "table_top" || prims[i].id == "table") && level_box(prims[i])) table = i;
  }
  if (table < 0) {
    double best = 0;
    for (std::size_t i = 0; i < prims.size(); ++i) {
      const double area = prims[i].shape.box_size.x() * prims[i].shape.box_size.y();
      if (level_box(prims[i]) && area > best) {
        best = area;
        table = static_cast<int>(i);
      }
    }
  }
  if (table < 0) {
    root["world"]["collision_objects"].Fail("no level box to serve as the table");
  }
  const Primitive& tp = prims[table];
  Table& t = scene.tables.at(0);
  t.X_WT = tp.X_WP;
  t.X_WT.translation().z() += tp.shape.box_size.z() / 2;
  t.size_x = tp.shape.box_size.x();
  t.size_y = tp.shape.box_size.y();
  t.thickness = tp.shape.box_size.z();
  t.origin.field = tp.field;
  const double top = t.X_WT.translation().z();
  const Polygon2 table_outline = TableFootprint(t);

  // Objects rest on the table (MoveIt scenes are not physical: within the tolerance they
  // are placed onto it); everything else is a fixture.
  for (std::size_t i = 0; i < prims.size(); ++i) {
    if (static_cast<int>(i) == table) continue;
    const Primitive& p = prims[i];
    const double gap = LowestPoint(p.shape, p.X_WP) - top;
    const bool over_table = PointInConvexPolygon(table_outline, p.X_WP.translation().head<2>());
    if (over_table && std::abs(gap) <= options.moveit_support_tolerance) {
      SceneObject o;
      o.id = p.id;
      o.shape = p.shape;
      o.X_WO = p.X_WP;
      o.X_WO.translation().z() -= gap;
      o.origin.field = p.field;
      if (std::abs(gap) > 1e-6) {
        warn(fmt::format("{} ('{}'): placed onto the table (its bottom was {:+.4f} m from the top)",
                         p.field, p.id, gap));
      }
      scene.objects.push_back(std::move(o));
    } else {
      scene.fixtures.push_back({p.id, p.shape, p.X_WP, {p.field}});
    }
  }

  // MoveIt scenes may let obstacles interpenetrate; the world cannot simulate that, so an
  // object that overlaps another object or a fixture stays where it is, as a fixture (and
  // so, in turn, may others).
  constexpr double kOverlapTolerance = 1e-3;  // as the scene check's
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < scene.objects.size() && !changed; ++i) {
      const SceneObject& o = scene.objects[i];
      std::string other;
      for (std::size_t j = 0; j < scene.objects.size() && other.empty(); ++j) {
        if (j != i && ShapesOverlap(o.shape, o.X_WO, scene.objects[j].shape, scene.objects[j].X_WO,
                                    kOverlapTolerance))
          other = "object '" + scene.objects[j].id + "'";
      }
      for (const auto& f : scene.fixtures) {
        if (other.empty() && ShapesOverlap(o.shape, o.X_WO, f.shape, f.X_WF, kOverlapTolerance))
          other = "fixture '" + f.id + "'";
      }
      if (other.empty()) continue;
      warn(fmt::format("{} ('{}'): overlaps {}; kept in place as a fixture", o.origin.field, o.id,
                       other));
      scene.fixtures.push_back({o.id, o.shape, o.X_WO, o.origin});
      scene.objects.erase(scene.objects.begin() + static_cast<long>(i));
      changed = true;
    }
  }

  // One robot, at the virtual joint's transform, with the joint values the scene gives.
  SceneRobot robot;
  robot.id = root.Has("robot_model_name") ? root["robot_model_name"].AsString() : "robot";
  if (robot.id.empty()) robot.id = "robot";
  robot.description = options.moveit_robot_description;
  robot.description_path = ResolveDataUri(robot.description, fs::path(root.source()).parent_path());
  robot.origin.field = "robot_state";
  if (root.Has("robot_state") && root["robot_state"].Has("multi_dof_joint_state")) {
    const YamlField mdj = root["robot_state"]["multi_dof_joint_state"];
    if (mdj.Has("transforms") && mdj["transforms"].size() > 0) {
      const YamlField tf = mdj["transforms"][0];
      const auto p = tf["translation"].AsDoubles(3);
      robot.X_WB = MakePose({p[0], p[1], p[2]}, ParseMoveItQuaternion(tf["rotation"]));
    }
  }
  const RobotDescription description = LoadRobotDescription(robot.description_path.string());
  robot.initial_joints.assign(description.joints.size(), 0.0);
  bool set = false;
  if (root.Has("robot_state") && root["robot_state"].Has("joint_state")) {
    const YamlField js = root["robot_state"]["joint_state"];
    const auto names = js["name"].AsStrings();
    const auto values = js["position"].AsDoubles(static_cast<int>(names.size()));
    for (std::size_t i = 0; i < names.size(); ++i) {
      const int j = description.JointIndex(names[i]);
      if (j >= 0) robot.initial_joints[j] = values[i];
      set = set || (j >= 0 && values[i] != 0.0);
    }
  }
  const std::vector<double> unset = !options.moveit_unset_joints.empty()
                                        ? options.moveit_unset_joints
                                    : description.config ? description.config->ready
                                                         : std::vector<double>{};
  if (!set && !options.moveit_keep_unset_joints && unset.size() == description.joints.size()) {
    robot.initial_joints = unset;
    warn(fmt::format("robot_state: no joint is set; robot '{}' starts in [{}]", robot.id,
                     fmt::join(robot.initial_joints, ", ")));
  }
  for (std::size_t j = 0; j < description.joints.size(); ++j) {
    const auto& joint = description.joints[j];
    const double clamped = std::clamp(robot.initial_joints[j], joint.lower, joint.upper);
    if (clamped != robot.initial_joints[j]) {
      warn(fmt::format("robot_state: {} = {} is outside [{}, {}]; clamped to {}", joint.name,
                       robot.initial_joints[j], joint.lower, joint.upper, clamped));
      robot.initial_joints[j] = clamped;
    }
  }
  scene.robots.push_back(std::move(robot));
  return scene;
}

void EmitPose(YAML::Emitter& e, const Pose& X) {
  const Eigen::Vector3d p = X.translation();
  const Eigen::Vector3d rpy = RollPitchYaw(X.rotation());
  e << YAML::Flow << YAML::BeginMap;
  e << YAML::Key << "position" << YAML::Value << YAML::Flow << YAML::BeginSeq << p.x() << p.y()
    << p.z() << YAML::EndSeq;
  if (rpy.head<2>().norm() < 1e-12) {
    e << YAML::Key << "yaw" << YAML::Value << rpy.z();
  } else {
    e << YAML::Key << "rpy" << YAML::Value << YAML::Flow << YAML::BeginSeq << rpy.x() << rpy.y()
      << rpy.z() << YAML::EndSeq;
  }
  e << YAML::EndMap;
}

void EmitShape(YAML::Emitter& e, const Shape& s) {
  e << YAML::Key << "shape" << YAML::Value << ShapeKindName(s.kind);
  if (s.kind == Shape::Kind::kBox) {
    e << YAML::Key << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq << s.box_size.x()
      << s.box_size.y() << s.box_size.z() << YAML::EndSeq;
  } else {
    e << YAML::Key << "radius" << YAML::Value << s.radius;
    e << YAML::Key << "height" << YAML::Value << s.length;
  }
}

// FNV-1a, 64 bit.
std::uint64_t Fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

namespace {

SceneFormat DetectFormat(const YamlField& root) {
  if (!root.IsMap()) root.Fail("a scene file must be a YAML map");
  if (root.Has("mrtmp_scene")) return SceneFormat::kMrtmp;
  if (root.Has("world") && root["world"].Has("collision_objects")) return SceneFormat::kMoveIt;
  throw ConfigError(root.source(), "", "",
                    "not a scene: expected 'mrtmp_scene: 1' (mrtmp scene) or "
                    "'world.collision_objects' (MoveIt PlanningScene)");
}

}  // namespace

std::vector<std::pair<std::string, std::string>> MoveItAllowedCollisions(
    const std::string& yaml_text, const std::string& source) {
  const YamlField root = YamlField::Parse(yaml_text, source);
  std::vector<std::pair<std::string, std::string>> out;
  if (!root.Has("allowed_collision_matrix")) return out;
  const YamlField acm = root["allowed_collision_matrix"];
  const auto names = acm["entry_names"].AsStrings();
  const auto rows = acm["entry_values"].Elements();
  if (rows.size() != names.size())
    acm["entry_values"].Fail(fmt::format("{} rows for {} names", rows.size(), names.size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto row = rows[i].Elements();
    if (row.size() != names.size())
      rows[i].Fail(fmt::format("{} values for {} names", row.size(), names.size()));
    for (std::size_t j = i + 1; j < names.size(); ++j) {
      if (row[j].AsBool()) out.emplace_back(names[i], names[j]);
    }
  }
  return out;
}

SceneFormat DetectSceneFormat(const std::string& yaml_text, const std::string& source) {
  return DetectFormat(YamlField::Parse(yaml_text, source));
}

Scene ParseScene(const std::string& yaml_text, const std::string& source, const fs::path& base_dir,
                 const SceneLoadOptions& options, std::vector<std::string>* warnings) {
  const YamlField root = YamlField::Parse(yaml_text, source);
  return DetectFormat(root) == SceneFormat::kMrtmp ? ParseMrtmpScene(root, base_dir)
                                                   : ParseMoveItScene(root, options, warnings);
}

Scene LoadScene(const fs::path& path, const SceneLoadOptions& options,
                std::vector<std::string>* warnings) {
  Scene scene = ParseScene(ReadFile(path), path.string(), path.parent_path(), options, warnings);
  auto problems = ValidateScene(scene);
  if (!problems.empty()) throw SceneError(std::move(problems));
  return scene;
}

std::string SceneToYaml(const Scene& scene) {
  YAML::Emitter e;
  e.SetDoublePrecision(12);
  e << YAML::BeginMap;
  e << YAML::Key << "mrtmp_scene" << YAML::Value << kFormatVersion;
  e << YAML::Key << "name" << YAML::Value << scene.name;
  const auto emit_table = [&](const Table& t, bool with_id) {
    e << YAML::BeginMap;
    if (with_id) e << YAML::Key << "id" << YAML::Value << t.id;
    e << YAML::Key << "pose" << YAML::Value;
    EmitPose(e, t.X_WT);
    e << YAML::Key << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq << t.size_x << t.size_y
      << YAML::EndSeq;
    e << YAML::Key << "thickness" << YAML::Value << t.thickness;
    e << YAML::EndMap;
  };
  if (scene.tables.size() == 1 && scene.tables.front().id == "table") {
    e << YAML::Key << "table" << YAML::Value;
    emit_table(scene.tables.front(), false);
  } else {
    e << YAML::Key << "tables" << YAML::Value << YAML::BeginSeq;
    for (const auto& t : scene.tables) emit_table(t, true);
    e << YAML::EndSeq;
  }

  e << YAML::Key << "robots" << YAML::Value << YAML::BeginSeq;
  for (const auto& r : scene.robots) {
    e << YAML::BeginMap << YAML::Key << "id" << YAML::Value << r.id;
    e << YAML::Key << "description" << YAML::Value << r.description;
    e << YAML::Key << "base" << YAML::Value;
    EmitPose(e, r.X_WB);
    e << YAML::Key << "initial_joints" << YAML::Value << YAML::Flow << r.initial_joints;
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;

  e << YAML::Key << "safe_regions" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : scene.safe_regions) {
    e << YAML::BeginMap << YAML::Key << "id" << YAML::Value << s.id;
    e << YAML::Key << "pose" << YAML::Value;
    EmitPose(e, s.X_WS);
    e << YAML::Key << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq << s.size_x << s.size_y
      << YAML::EndSeq;
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;

  e << YAML::Key << "targets" << YAML::Value << YAML::Flow << scene.targets;

  e << YAML::Key << "objects" << YAML::Value << YAML::BeginSeq;
  for (const auto& o : scene.objects) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << o.id;
    EmitShape(e, o.shape);
    e << YAML::Key << "mass" << YAML::Value << o.mass;
    e << YAML::Key << "pose" << YAML::Value;
    EmitPose(e, o.X_WO);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;

  if (!scene.fixtures.empty()) {
    e << YAML::Key << "fixtures" << YAML::Value << YAML::BeginSeq;
    for (const auto& f : scene.fixtures) {
      e << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << f.id;
      EmitShape(e, f.shape);
      e << YAML::Key << "pose" << YAML::Value;
      EmitPose(e, f.X_WF);
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
  }
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

namespace {

// Canonical text of the content, values rounded to 1e-9 so that a scene that went
// through a message (poses as quaternions) has the same digest as the original.
std::string Digest(const Scene& scene, bool object_poses) {
  std::string text;
  auto num = [&](double v) {
    const double r = std::round(v * 1e9) / 1e9;
    text += fmt::format("{:.9f},", r == 0 ? 0.0 : r);
  };
  auto pose = [&](const Pose& X) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 4; ++j) num(X.matrix()(i, j));
    }
  };
  auto shape = [&](const Shape& s) {
    text += ShapeKindName(s.kind);
    text += ':';
    if (s.kind == Shape::Kind::kBox) {
      for (int i = 0; i < 3; ++i) num(s.box_size[i]);
    } else {
      num(s.radius);
      num(s.length);
    }
  };
  text += "name=" + scene.name;
  for (const auto& t : scene.tables) {
    // A lone table named "table" digests as before tables had names.
    text += t.id == "table" && scene.tables.size() == 1 ? ";table=" : ";table=" + t.id + ":";
    pose(t.X_WT);
    num(t.size_x);
    num(t.size_y);
    num(t.thickness);
  }
  for (const auto& o : scene.objects) {
    text += ";object=" + o.id + ":";
    shape(o.shape);
    if (object_poses) pose(o.X_WO);
    num(o.mass);
  }
  for (const auto& f : scene.fixtures) {
    text += ";fixture=" + f.id + ":";
    shape(f.shape);
    pose(f.X_WF);
  }
  for (const auto& r : scene.robots) {
    text += ";robot=" + r.id + ":" + r.description + ":";
    pose(r.X_WB);
    for (double q : r.initial_joints) num(q);
  }
  for (const auto& s : scene.safe_regions) {
    text += ";safe=" + s.id + ":";
    pose(s.X_WS);
    num(s.size_x);
    num(s.size_y);
  }
  text += ";targets=";
  for (const auto& t : scene.targets) text += t + ",";
  return fmt::format("{:016x}", Fnv1a(text));
}

}  // namespace

std::string SceneDigest(const Scene& scene) { return Digest(scene, true); }

std::string FixedSceneDigest(const Scene& scene) { return Digest(scene, false); }

}  // namespace mrtmp
