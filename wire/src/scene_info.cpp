#include "mrtmp/wire/scene_info.h"

#include <map>

#include <fmt/format.h>

#include "mrtmp/wire/convert.h"

namespace mrtmp::wire {

msg::SceneInfo EncodeScene(const Scene& scene) {
  msg::SceneInfo info;
  info.scene_name(scene.name);
  for (const Table& t : scene.tables) {
    msg::TableInfo m;
    TableToMsg(t, m);
    info.tables().push_back(std::move(m));
  }
  std::map<std::string, std::uint16_t> index;  // description reference -> entry
  for (const SceneRobot& r : scene.robots) {
    auto [it, added] = index.emplace(r.description, static_cast<std::uint16_t>(index.size()));
    if (added) {
      msg::RobotDescription d;
      d.uri(r.description);
      info.descriptions().push_back(std::move(d));
    }
    msg::RobotSpec m;
    m.robot_id(r.id);
    PoseToMsg(r.X_WB, m.base_pose());
    m.description_index(it->second);
    m.initial_joints(r.initial_joints);
    info.robots().push_back(std::move(m));
  }
  for (const SafeRegion& s : scene.safe_regions) {
    msg::SafeRegionInfo m;
    m.region_id(s.id);
    PoseToMsg(s.X_WS, m.pose());
    m.size_x(s.size_x);
    m.size_y(s.size_y);
    info.safe_regions().push_back(std::move(m));
  }
  for (const auto& f : scene.fixtures) {
    msg::FixtureInfo m;
    m.fixture_id(f.id);
    ShapeToMsg(f.shape, m.shape());
    PoseToMsg(f.X_WF, m.pose());
    info.fixtures().push_back(std::move(m));
  }
  for (const auto& o : scene.objects) {
    info.object_ids().push_back(o.id);
    info.object_cells().push_back(scene.NearestTable(o.X_WO.translation().head<2>()).id);
  }
  for (const auto& t : scene.targets) info.target_ids().push_back(t);
  info.fixed_digest(FixedSceneDigest(scene));
  return info;
}

Scene DecodeScene(const msg::SceneInfo& info) {
  Scene s;
  s.name = info.scene_name().to_string();
  s.source = "world";
  s.tables = TablesFromMsg(info);
  for (const auto& r : info.robots()) {
    SceneRobot robot;
    robot.id = r.robot_id().to_string();
    robot.description = info.descriptions()[r.description_index()].uri().to_string();
    robot.X_WB = PoseFromMsg(r.base_pose());
    robot.initial_joints = r.initial_joints();
    s.robots.push_back(std::move(robot));
  }
  for (const auto& m : info.safe_regions()) {
    SafeRegion r;
    r.id = m.region_id().to_string();
    r.X_WS = PoseFromMsg(m.pose());
    r.size_x = m.size_x();
    r.size_y = m.size_y();
    s.safe_regions.push_back(std::move(r));
  }
  for (const auto& m : info.fixtures()) {
    s.fixtures.push_back({m.fixture_id().to_string(), ShapeFromMsg(m.shape()), PoseFromMsg(m.pose()), {}});
  }
  for (const auto& t : info.target_ids()) s.targets.push_back(t.to_string());
  return s;
}

ServedScene DecodeServedScene(const msg::SceneInfo& info) {
  ServedScene s;
  s.statics = DecodeScene(info);
  for (const auto& id : info.object_ids()) s.object_ids.push_back(id.to_string());
  s.digest = info.scene_digest().to_string();
  s.fixed_digest = info.fixed_digest().to_string();
  s.first_version = info.first_version();
  for (const auto& t : info.tables()) {
    ServedScene::Cell c{t.id().to_string(), t.scene_digest().to_string(),
                        t.fixed_digest().to_string(), t.object_count(), {}};
    for (const auto& near : t.simulated_with()) c.simulated_with.push_back(near.to_string());
    s.cells.push_back(std::move(c));
  }
  for (const auto& r : info.robots()) {
    const auto& d = info.descriptions()[r.description_index()];
    s.descriptions[r.robot_id().to_string()] = {d.uri().to_string(), d.urdf(), d.srdf(),
                                                d.config()};
    if (!r.meets().empty()) {
      auto& meets = s.meets[r.robot_id().to_string()];
      for (const auto& m : r.meets()) meets.push_back(m.to_string());
    }
  }
  return s;
}

Check CheckSceneInfo(const msg::SceneInfo& s) {
  if (s.tables().empty()) return Fails("no table");
  for (const auto& t : s.tables()) {
    if (Check c = CheckPose(t.pose()); !c) return c;
  }
  for (const auto& r : s.robots()) {
    if (r.description_index() >= s.descriptions().size()) {
      return Fails(fmt::format("robot {} names description {} of {}", r.robot_id().to_string(),
                               r.description_index(), s.descriptions().size()));
    }
    if (Check c = CheckPose(r.base_pose()); !c) return c;
  }
  for (const auto& f : s.fixtures()) {
    if (Check c = CheckShape(f.shape()); !c) return c;
    if (Check c = CheckPose(f.pose()); !c) return c;
  }
  for (const auto& r : s.safe_regions()) {
    if (Check c = CheckPose(r.pose()); !c) return c;
  }
  return Ok{};
}

}  // namespace mrtmp::wire
