#include "shards.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Geometry>

#include "contact_monitor.h"
#include "mrtmp/common/robot_model.h"

namespace mrtmp::world::internal {
namespace {

// A box (full sides `size`, centred at X_WC) or a sphere: what a cell holds, or an arm's
// reach.
struct Volume {
  bool sphere = true;
  Pose X_WC = Pose::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double radius = 0;
};

double Distance(const Volume& box, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p_C = box.X_WC.inverse() * p_W;
  const Eigen::Vector3d h = box.size / 2;
  return (p_C - p_C.cwiseMax(-h).cwiseMin(h)).norm();
}

// Whether the sphere `reach` touches the volume v.
bool Touches(const Volume& reach, const Volume& v) {
  const Eigen::Vector3d c = reach.X_WC.translation();
  if (v.sphere) return (c - v.X_WC.translation()).norm() <= reach.radius + v.radius;
  return Distance(v, c) <= reach.radius;
}

// A flat area (table top, safe region) with room above it for what stands on it.
Volume Area(const Pose& X_WS, double size_x, double size_y, double below, double above) {
  Volume v;
  v.sphere = false;
  v.X_WC = X_WS * Eigen::Translation3d(0, 0, (above - below) / 2);
  v.size = Eigen::Vector3d(size_x, size_y, above + below);
  return v;
}

std::size_t NearestTableIndex(const Scene& scene, const Eigen::Vector3d& p_W) {
  return static_cast<std::size_t>(&scene.NearestTable(p_W.head<2>()) - scene.tables.data());
}

struct Cells {
  std::vector<std::size_t> of_object, of_robot, of_region;
};

// The bounding radius of the largest object: what an arm holds reaches at most its
// diameter past the fingers.
double LargestObject(const WorldState& state) {
  double largest = 0;
  for (const auto& o : state.objects()) largest = std::max(largest, BoundingRadius(o.object.shape));
  return largest;
}

// Each robot's reach (RobotModel::Reach) in the world, grown by the diameter of the
// largest object it could hold.
std::vector<Volume> ReachVolumes(const WorldState& state, double largest) {
  std::vector<RobotModel::ReachSphere> by_description;
  for (const auto& d : state.descriptions()) by_description.push_back(RobotModel(d).Reach());
  std::vector<Volume> reach;
  for (const auto& r : state.robots()) {
    const auto& s = by_description[r.description_index];
    Volume v;
    v.X_WC = Pose(Eigen::Translation3d(r.robot.X_WB * s.p_B));
    v.radius = s.radius + 2 * largest;
    reach.push_back(v);
  }
  return reach;
}

Cells AssignCells(const WorldState& state) {
  const Scene& scene = state.scene();
  Cells c;
  for (const auto& r : state.robots()) {
    c.of_robot.push_back(NearestTableIndex(scene, r.robot.X_WB.translation()));
  }
  for (const auto& s : scene.safe_regions) {
    c.of_region.push_back(NearestTableIndex(scene, s.X_WS.translation()));
  }
  for (const auto& o : state.objects()) {
    const Eigen::Vector3d p = o.object.X_WO.translation();
    const int holder = o.held_by.empty() ? -1 : state.RobotIndex(o.held_by);
    // Held: its holder's cell; over a safe region: the region's (which may lie nearer
    // another table than the object's own position does); else the nearest table's.
    std::size_t cell = NearestTableIndex(scene, p);
    for (std::size_t r = 0; r < scene.safe_regions.size(); ++r) {
      const SafeRegion& s = scene.safe_regions[r];
      if (PointInConvexPolygon(RectangleFootprint(s.X_WS, s.size_x / 2, s.size_y / 2), p.head<2>()))
        cell = c.of_region[r];
    }
    c.of_object.push_back(holder >= 0 ? c.of_robot[holder] : cell);
  }
  return c;
}

}  // namespace

std::vector<Shard> PlanShards(const WorldState& state, bool separate) {
  const Scene& scene = state.scene();
  const std::size_t n = scene.tables.size();
  const Cells cells = AssignCells(state);
  // Union-find over the tables.
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](std::size_t t) {
    while (parent[t] != t) t = parent[t] = parent[parent[t]];
    return t;
  };
  const auto join = [&](std::size_t a, std::size_t b) { parent[find(a)] = find(b); };
  if (!separate) {
    for (std::size_t t = 1; t < n; ++t) join(t, 0);
  } else if (n > 1) {
    const double largest = LargestObject(state);
    // What stands on a table or a safe region, and the table's own thickness.
    const double above = 2 * largest + 0.05;
    // Objects slide and tip: a table or safe region within an object's diameter of
    // another cell's could pass an object across (the support plane is one half-space).
    // Their bounding circles, horizontally, to err on the side of one system.
    const auto circle = [](const Pose& X_WC, double size_x, double size_y) {
      return std::pair<Eigen::Vector2d, double>(X_WC.translation().head<2>(),
                                                std::hypot(size_x, size_y) / 2);
    };
    std::vector<std::vector<Volume>> held(n);
    std::vector<std::vector<std::pair<Eigen::Vector2d, double>>> areas(n);
    for (std::size_t t = 0; t < n; ++t) {
      const Table& table = scene.tables[t];
      held[t].push_back(Area(table.X_WT, table.size_x, table.size_y, table.thickness, above));
      areas[t].push_back(circle(table.X_WT, table.size_x, table.size_y));
    }
    for (std::size_t s = 0; s < scene.safe_regions.size(); ++s) {
      const SafeRegion& r = scene.safe_regions[s];
      held[cells.of_region[s]].push_back(Area(r.X_WS, r.size_x, r.size_y, 0.01, above));
      areas[cells.of_region[s]].push_back(circle(r.X_WS, r.size_x, r.size_y));
    }
    for (std::size_t i = 0; i < state.objects().size(); ++i) {
      const auto& o = state.objects()[i].object;
      Volume v;
      v.X_WC = Pose(Eigen::Translation3d(o.X_WO.translation()));
      v.radius = BoundingRadius(o.shape);
      held[cells.of_object[i]].push_back(v);
    }
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = a + 1; b < n; ++b) {
        for (const auto& [ca, ra] : areas[a]) {
          for (const auto& [cb, rb] : areas[b]) {
            if ((ca - cb).norm() <= ra + rb + 2 * largest) join(a, b);
          }
        }
      }
    }
    const std::vector<Volume> reach = ReachVolumes(state, largest);
    for (std::size_t a = 0; a < reach.size(); ++a) {
      const std::size_t ca = cells.of_robot[a];
      for (std::size_t t = 0; t < n; ++t) {
        if (find(t) == find(ca)) continue;
        const bool touches = std::any_of(held[t].begin(), held[t].end(),
                                         [&](const Volume& v) { return Touches(reach[a], v); });
        if (touches) join(t, ca);
      }
      for (std::size_t b = 0; b < reach.size(); ++b) {
        if (find(cells.of_robot[b]) != find(ca) && Touches(reach[a], reach[b])) {
          join(cells.of_robot[b], ca);
        }
      }
    }
  }
  std::vector<Shard> shards;
  std::vector<int> index(n, -1);
  for (std::size_t t = 0; t < n; ++t) {
    const std::size_t root = find(t);
    if (index[root] < 0) {
      index[root] = static_cast<int>(shards.size());
      shards.emplace_back();
    }
    shards[index[root]].tables.push_back(t);
  }
  for (std::size_t i = 0; i < cells.of_object.size(); ++i) {
    shards[index[find(cells.of_object[i])]].objects.push_back(i);
  }
  for (std::size_t r = 0; r < cells.of_robot.size(); ++r) {
    shards[index[find(cells.of_robot[r])]].robots.push_back(r);
  }
  for (std::size_t r = 0; r < cells.of_region.size(); ++r) {
    shards[index[find(cells.of_region[r])]].regions.push_back(r);
  }
  return shards;
}

std::vector<std::vector<std::size_t>> ArmsThatCanMeet(const WorldState& state) {
  const std::vector<Volume> reach = ReachVolumes(state, LargestObject(state));
  std::vector<std::vector<std::size_t>> meets(reach.size());
  for (std::size_t a = 0; a < reach.size(); ++a) {
    for (std::size_t b = 0; b < reach.size(); ++b) {
      // Each grown by the largest object: two held objects can meet between the arms.
      if (Touches(reach[a], reach[b])) meets[a].push_back(b);
    }
  }
  return meets;
}

Scene ShardScene(const WorldState& state, const Shard& shard) {
  const Scene& scene = state.scene();
  Scene out = scene;
  out.tables.clear();
  out.objects.clear();
  out.robots.clear();
  out.safe_regions.clear();
  out.targets.clear();
  for (std::size_t t : shard.tables) out.tables.push_back(scene.tables[t]);
  for (std::size_t r : shard.regions) out.safe_regions.push_back(scene.safe_regions[r]);
  for (std::size_t i : shard.objects) {
    const ObjectRecord& r = state.objects()[i];
    out.objects.push_back(r.object);
    if (r.is_target) out.targets.push_back(r.object.id);
  }
  for (std::size_t r : shard.robots) out.robots.push_back(state.robots()[r].robot);
  return out;
}

}  // namespace mrtmp::world::internal
