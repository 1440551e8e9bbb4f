// Seeded clutter scenes in the paper's setup (paper sec. 4).
#include "mrtmp/common/scene_generator.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/robot_description.h"

namespace mrtmp {

SeededRandom::SeededRandom(std::uint64_t seed) : state_(seed) {}

std::uint64_t SeededRandom::NextU64() {
  // splitmix64: fully specified, identical on every platform.
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

double SeededRandom::Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

double SeededRandom::Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

std::uint64_t SeededRandom::Index(std::uint64_t n) { return NextU64() % n; }

bool WithinGeneratorReach(const SceneRobot& robot, const Eigen::Vector2d& p_W,
                          const ClutterOptions& options) {
  const double d = (p_W - robot.X_WB.translation().head<2>()).norm();
  return d >= options.reach_min && d <= options.reach_max;
}

namespace {

constexpr double kTableHeight = 0.75;    // m, top of the table above the floor
constexpr double kRobotStandOff = 0.10;  // m from the table edge to a robot's base
constexpr double kEdgeMargin = 0.04;     // m kept free along the table's edges
constexpr double kCanRadius = 0.03;      // MotionBenchMaker's cans: r 3 cm, h 12 cm
constexpr double kCanHeight = 0.12;
constexpr double kBoxSide = 0.055;  // boxes fit the default hand's 8 cm grip
constexpr double kBoxHeight = 0.12;
constexpr double kMass = 0.2;

[[noreturn]] void Fail(const std::string& field, const std::string& value, const std::string& why) {
  throw ConfigError("generator", field, value, why);
}

// Where a robot's safe region lies in its base frame, and its size.
constexpr double kSafeRegionX = -0.10;
constexpr double kSafeRegionY = 0.51;
constexpr double kSafeRegionSizeX = 0.36;
constexpr double kSafeRegionSizeY = 0.48;

// Robots and table: two facing across the table, or R spread along a square table's sides.
void PlaceRobots(Scene& scene, const ClutterOptions& o) {
  if (o.robot_descriptions.empty())
    throw ConfigError("generator", "robot_descriptions", "", "no robot model given");
  // Each model's path and, unless the options say, the ready pose of its robot YAML.
  std::vector<std::filesystem::path> paths;
  std::vector<std::vector<double>> initial;
  for (const auto& d : o.robot_descriptions) {
    paths.push_back(ResolveDataUri(d, {}));
    initial.push_back(o.initial_joints.empty()
                          ? LoadRobotDescription(paths.back().string()).Config().ready
                          : o.initial_joints);
  }
  const auto add_robot = [&](int i, const Eigen::Vector2d& p, double yaw) {
    SceneRobot r;
    const std::size_t model = static_cast<std::size_t>(i) % o.robot_descriptions.size();
    r.id = fmt::format("r{}", i + 1);
    r.description = o.robot_descriptions[model];
    r.description_path = paths[model];
    r.X_WB = MakePose({p.x(), p.y(), kTableHeight}, 0, 0, yaw);
    r.initial_joints = initial[model];
    r.origin.field = fmt::format("robots[{}]", i);
    scene.robots.push_back(r);
    // A safe region beside the robot's right shoulder, off the table: 12 slots (3 x 4,
    // 0.12 m apart) between 0.33 and 0.72 m from the base, where a side grasp reaches
    // (nearer ones the arm reaches only folded onto itself).
    SafeRegion s;
    s.id = fmt::format("safe_{}", r.id);
    s.X_WS = r.X_WB * MakePose({kSafeRegionX, -kSafeRegionY, 0}, 0, 0, 0);
    s.size_x = kSafeRegionSizeX;
    s.size_y = kSafeRegionSizeY;
    s.origin.field = fmt::format("safe_regions[{}]", scene.safe_regions.size());
    scene.safe_regions.push_back(s);
    // Two facing robots have room beside the left shoulder too (around a larger table it
    // is the neighbour's right).
    if (o.robots == 2) {
      s.id = fmt::format("safe_{}_left", r.id);
      s.X_WS = r.X_WB * MakePose({kSafeRegionX, kSafeRegionY, 0}, 0, 0, 0);
      s.origin.field = fmt::format("safe_regions[{}]", scene.safe_regions.size());
      scene.safe_regions.push_back(s);
    }
  };
  Table& table = scene.tables.at(0);
  table.X_WT = MakePose({0, 0, kTableHeight}, 0, 0, 0);
  table.thickness = 0.05;
  table.origin.field = "table";
  if (o.robots == 2) {
    table.size_x = 0.9;
    table.size_y = 1.0;
    const double x = table.size_x / 2 + kRobotStandOff;
    add_robot(0, {-x, 0}, 0);
    add_robot(1, {x, 0}, M_PI);
    return;
  }
  // R robots evenly along the perimeter of a square table, each facing its side's normal.
  const int per_side = (o.robots + 3) / 4;
  const double side = std::max(1.0, 0.8 * per_side);
  table.size_x = side;
  table.size_y = side;
  for (int i = 0; i < o.robots; ++i) {
    const int s = i % 4;  // side: -x, +y, +x, -y (counter-clockwise)
    const int k = i / 4;  // slot along the side
    const int on_side = (o.robots - s + 3) / 4;
    const double along = side * ((k + 0.5) / on_side - 0.5);
    const double out = side / 2 + kRobotStandOff;
    const double yaw_out = M_PI + s * M_PI / 2;  // direction from the centre to side s
    const Eigen::Vector2d n(std::cos(yaw_out), std::sin(yaw_out));
    const Eigen::Vector2d t(-n.y(), n.x());
    add_robot(i, out * n + along * t, yaw_out + M_PI);
  }
}

struct Candidate {
  Shape shape;
  double footprint_area;
};

}  // namespace

std::string RobotModelUri(const std::string& name) {
  if (name.find('/') != std::string::npos || name.find(".urdf") != std::string::npos) return name;
  return "mrtmp://robots/" + name + ".urdf";
}

namespace {

// K work cells: K two-robot scenes, renamed and moved into a row along y.
Scene GenerateCells(const ClutterOptions& o) {
  Scene scene;
  scene.name = fmt::format("clutter_k{}_n{}_c{}_s{}", o.cells, o.objects,
                           static_cast<int>(std::lround(o.clutter * 100)), o.seed);
  scene.source = "generator";
  scene.tables.clear();
  for (int k = 0; k < o.cells; ++k) {
    ClutterOptions one = o;
    one.cells = 0;
    one.robots = 2;
    one.seed = o.seed + static_cast<std::uint64_t>(k);
    Scene cell = GenerateClutterScene(one);
    const Eigen::Isometry3d X_WC(
        Eigen::Translation3d(0, (k - (o.cells - 1) / 2.0) * kCellPitch, 0));
    std::map<std::string, std::string> robot_ids, object_ids;
    for (auto& r : cell.robots) {
      const std::string id = fmt::format("r{}", scene.robots.size() + 1);
      robot_ids[r.id] = id;
      r.id = id;
      r.X_WB = X_WC * r.X_WB;
      r.origin.field = fmt::format("robots[{}]", scene.robots.size());
      scene.robots.push_back(r);
    }
    for (auto& s : cell.safe_regions) {
      // "safe_<robot>" or "safe_<robot>_left" (PlaceRobots)
      const bool left = s.id.ends_with("_left");
      const std::string owner = s.id.substr(5, s.id.size() - 5 - (left ? 5 : 0));
      s.id = "safe_" + robot_ids.at(owner) + (left ? "_left" : "");
      s.X_WS = X_WC * s.X_WS;
      s.origin.field = fmt::format("safe_regions[{}]", scene.safe_regions.size());
      scene.safe_regions.push_back(s);
    }
    for (auto& obj : cell.objects) {
      const std::string id = fmt::format("o{}", scene.objects.size() + 1);
      object_ids[obj.id] = id;
      obj.id = id;
      obj.X_WO = X_WC * obj.X_WO;
      obj.origin.field = fmt::format("objects[{}]", scene.objects.size());
      scene.objects.push_back(obj);
    }
    for (const auto& t : cell.targets) scene.targets.push_back(object_ids.at(t));
    Table table = cell.tables.at(0);
    table.id = fmt::format("cell{}", k + 1);
    table.X_WT = X_WC * table.X_WT;
    table.origin.field = fmt::format("tables[{}]", k);
    scene.tables.push_back(table);
  }
  return scene;
}

}  // namespace

Scene GenerateClutterScene(const ClutterOptions& o) {
  if (o.cells < 0 || o.cells > 64)
    Fail("cells", std::to_string(o.cells), "must be between 0 (one table) and 64");
  if (o.cells > 0 && static_cast<long>(o.cells) * o.objects > 4096) {
    Fail("objects", std::to_string(o.objects),
         fmt::format("{} cells of {} objects exceed the 4096 objects a scene may have", o.cells,
                     o.objects));
  }
  if (o.cells > 0) return GenerateCells(o);
  if (o.objects < 1) Fail("objects", std::to_string(o.objects), "must be at least 1");
  if (o.robots < 1) Fail("robots", std::to_string(o.robots), "must be at least 1");
  if (o.robots > 256) Fail("robots", std::to_string(o.robots), "at most 256 robots");
  if (o.num_targets < 0 || o.num_targets > o.objects) {
    Fail("num_targets", std::to_string(o.num_targets), "must be between 0 and the object count");
  }
  if (!(o.clutter >= 0 && o.clutter <= 1))
    Fail("clutter", fmt::format("{}", o.clutter), "must be in [0, 1]");
  if (!(o.box_fraction >= 0 && o.box_fraction <= 1)) {
    Fail("box_fraction", fmt::format("{}", o.box_fraction), "must be in [0, 1]");
  }
  if (!(o.min_gap >= 0)) Fail("min_gap", fmt::format("{}", o.min_gap), "must not be negative");

  Scene scene;
  scene.name = fmt::format("clutter_r{}_n{}_c{}_s{}", o.robots, o.objects,
                           static_cast<int>(std::lround(o.clutter * 100)), o.seed);
  scene.source = "generator";
  if (o.robots == 1) {
    // One robot: the two-robot table with its first arm.
    ClutterOptions two = o;
    two.robots = 2;
    PlaceRobots(scene, two);
    scene.robots.resize(1);
    scene.safe_regions.resize(1);
  } else {
    PlaceRobots(scene, o);
  }

  SeededRandom rng(o.seed);
  std::vector<Candidate> shapes;
  double total_area = 0;
  for (int i = 0; i < o.objects; ++i) {
    const bool box = rng.Uniform() < o.box_fraction;
    Candidate c{
        box ? Shape::Box(kBoxSide, kBoxSide, kBoxHeight) : Shape::Cylinder(kCanRadius, kCanHeight),
        box ? kBoxSide * kBoxSide : M_PI * kCanRadius * kCanRadius};
    total_area += c.footprint_area;
    shapes.push_back(c);
  }

  // Where objects may go: on the table (minus a margin) and within some robot's reach,
  // rasterised once (each robot marks the cells of its reach ring).
  const Table& table = scene.tables.at(0);  // centred on W's origin
  const double hx = table.size_x / 2 - kEdgeMargin;
  const double hy = table.size_y / 2 - kEdgeMargin;
  const double cell = std::max(0.01, 2 * std::max(hx, hy) / 1000);
  const int nx = static_cast<int>(std::ceil(2 * hx / cell));
  const int ny = static_cast<int>(std::ceil(2 * hy / cell));
  const auto centre_of = [&](int i, int j) {
    return Eigen::Vector2d(-hx + (i + 0.5) * cell, -hy + (j + 0.5) * cell);
  };
  std::vector<char> reachable(static_cast<std::size_t>(nx) * ny, 0);
  for (const auto& r : scene.robots) {
    const Eigen::Vector2d b = r.X_WB.translation().head<2>();
    const int i0 = std::max(0, static_cast<int>((b.x() - o.reach_max + hx) / cell));
    const int i1 = std::min(nx - 1, static_cast<int>((b.x() + o.reach_max + hx) / cell));
    const int j0 = std::max(0, static_cast<int>((b.y() - o.reach_max + hy) / cell));
    const int j1 = std::min(ny - 1, static_cast<int>((b.y() + o.reach_max + hy) / cell));
    for (int i = i0; i <= i1; ++i) {
      for (int j = j0; j <= j1; ++j) {
        if (WithinGeneratorReach(r, centre_of(i, j), o)) reachable[i * ny + j] = 1;
      }
    }
  }
  // Exact test for candidate points: on the table and within some robot's reach.
  auto placeable = [&](const Eigen::Vector2d& p) {
    if (std::abs(p.x()) > hx || std::abs(p.y()) > hy) return false;
    const int i = std::min(nx - 1, static_cast<int>((p.x() + hx) / cell));
    const int j = std::min(ny - 1, static_cast<int>((p.y() + hy) / cell));
    // A cell next to a reachable one may hold reachable points: check those exactly.
    bool near = false;
    for (int di = -1; di <= 1 && !near; ++di) {
      for (int dj = -1; dj <= 1 && !near; ++dj) {
        const int a = i + di, c = j + dj;
        near = a >= 0 && a < nx && c >= 0 && c < ny && reachable[a * ny + c];
      }
    }
    if (!near) return false;
    for (const auto& r : scene.robots) {
      if (WithinGeneratorReach(r, p, o)) return true;
    }
    return false;
  };
  // The clutter degree sets the covered share of the area the objects are scattered over:
  // a centred rectangle grown until its placeable part is large enough.
  const double coverage = 0.10 + 0.30 * o.clutter;
  const double needed = total_area / coverage;
  double scale = 0;
  double area = 0;
  for (scale = 0.05; scale <= 1.0 + 1e-9; scale += 0.01) {
    area = 0;
    for (int i = 0; i < nx; ++i) {
      for (int j = 0; j < ny; ++j) {
        const Eigen::Vector2d c = centre_of(i, j);
        if (reachable[i * ny + j] && std::abs(c.x()) <= hx * scale &&
            std::abs(c.y()) <= hy * scale) {
          area += cell * cell;
        }
      }
    }
    if (area >= needed) break;
  }
  scale = std::min(scale, 1.0);
  if (area < total_area / 0.45) {
    Fail("objects", std::to_string(o.objects),
         fmt::format("{} objects do not fit within reach on a {:.2f} x {:.2f} m table", o.objects,
                     table.size_x, table.size_y));
  }

  const double z = kTableHeight + kCanHeight / 2;  // cans and boxes are equally tall
  std::vector<Polygon2> placed;
  constexpr int kAttemptsPerObject = 20000;
  for (int i = 0; i < o.objects; ++i) {
    bool ok = false;
    for (int attempt = 0; attempt < kAttemptsPerObject && !ok; ++attempt) {
      // y first, then x: the order of the draws is part of what a seed means (in one
      // constructor call it was left to the compiler, and clang drew x first).
      const double y = rng.Uniform(-hy * scale, hy * scale);
      const double x = rng.Uniform(-hx * scale, hx * scale);
      const Eigen::Vector2d p(x, y);
      const double yaw = rng.Uniform(-M_PI, M_PI);
      if (!placeable(p)) continue;
      const Pose X_WO = MakePose({p.x(), p.y(), z}, 0, 0, yaw);
      // Grow the footprint by half the gap on each side, so neighbours keep min_gap apart.
      const Shape& s = shapes[i].shape;
      const Polygon2 grown = s.kind == Shape::Kind::kBox
                                 ? RectangleFootprint(X_WO, s.box_size.x() / 2 + o.min_gap / 2,
                                                      s.box_size.y() / 2 + o.min_gap / 2)
                                 : CircleFootprint(p, s.radius + o.min_gap / 2);
      ok = std::none_of(placed.begin(), placed.end(),
                        [&](const Polygon2& q) { return ConvexPolygonsOverlap(grown, q); });
      if (!ok) continue;
      placed.push_back(grown);
      SceneObject obj;
      obj.id = fmt::format("o{}", i + 1);
      obj.shape = s;
      obj.X_WO = X_WO;
      obj.mass = kMass;
      obj.origin.field = fmt::format("objects[{}]", i);
      scene.objects.push_back(obj);
    }
    if (!ok) {
      Fail("objects", std::to_string(o.objects),
           fmt::format("could not place object {} of {} at clutter {} (table too full)", i + 1,
                       o.objects, o.clutter));
    }
  }

  // Targets: distinct objects, drawn at random (every object is within some robot's reach).
  std::vector<std::string> ids;
  for (const auto& obj : scene.objects) ids.push_back(obj.id);
  rng.Shuffle(ids);
  scene.targets.assign(ids.begin(), ids.begin() + o.num_targets);
  return scene;
}

std::vector<std::string> AddDefaultSafeRegions(Scene& scene) {
  std::vector<std::string> out;
  const double top = scene.TableTop();
  std::vector<Polygon2> taken;
  for (const auto& t : scene.tables) taken.push_back(TableFootprint(t));
  for (const auto& f : scene.fixtures) {
    // What stands above the table top's height is in the way; legs and stands are not.
    if (HighestPoint(f.shape, f.X_WF) > top + 1e-3) taken.push_back(Footprint(f.shape, f.X_WF));
  }
  for (const auto& o : scene.objects) taken.push_back(Footprint(o.shape, o.X_WO));
  for (const auto& r : scene.safe_regions)
    taken.push_back(RectangleFootprint(r.X_WS, r.size_x / 2, r.size_y / 2));
  for (const auto& robot : scene.robots) {
    std::vector<Polygon2> others = taken;
    for (const auto& r : scene.robots) {
      if (r.id != robot.id) others.push_back(CircleFootprint(r.X_WB.translation().head<2>(), 0.2));
    }
    bool placed = false;
    for (const double side : {-1.0, 1.0}) {
      Pose X_WS = robot.X_WB * MakePose({kSafeRegionX, side * kSafeRegionY, 0}, 0, 0, 0);
      X_WS.translation().z() = top;
      const Polygon2 outline = RectangleFootprint(X_WS, kSafeRegionSizeX / 2, kSafeRegionSizeY / 2);
      bool free = true;
      for (const auto& p : others) free = free && !ConvexPolygonsOverlap(outline, p, 1e-6);
      if (!free) continue;
      SafeRegion s;
      s.id = fmt::format("safe_{}", robot.id);
      s.X_WS = X_WS;
      s.size_x = kSafeRegionSizeX;
      s.size_y = kSafeRegionSizeY;
      s.origin.field = fmt::format("safe_regions[{}] (added)", scene.safe_regions.size());
      const Eigen::Vector3d p = X_WS.translation();
      out.push_back(fmt::format(
          "{}: added safe region '{}' beside robot '{}''s {} shoulder, centre [{:.3f}, {:.3f}, "
          "{:.3f}], {} x {} m",
          scene.source, s.id, robot.id, side < 0 ? "right" : "left", p.x(), p.y(), p.z(), s.size_x,
          s.size_y));
      taken.push_back(outline);
      scene.safe_regions.push_back(std::move(s));
      placed = true;
      break;
    }
    if (!placed) {
      out.push_back(fmt::format("{}: no free place for a safe region beside robot '{}'",
                                scene.source, robot.id));
    }
  }
  return out;
}

}  // namespace mrtmp
