#pragma once

/// @file
/// The static scene on the wire (topic world/scene, msg::SceneInfo): the world encodes,
/// agents and the allocator decode, both here. The world adds
/// what only it knows (digests, versions, what each cell's agents read, the URDF texts).

#include <string>

#include "mrtmp/common/error.h"
#include "mrtmp/common/scene.h"
#include "mrtmp/common/world_messages.h"
#include "mrtmp/msg/world.h"

namespace mrtmp::wire {

/// The scene's statics: name, tables, robots (their description references, one
/// msg::RobotDescription per distinct reference, the URDF text left empty), safe regions,
/// fixtures, the objects' ids with the table each is nearest, the targets and the fixed
/// digest (FixedSceneDigest). Objects themselves travel on their own topic.
msg::SceneInfo EncodeScene(const Scene& scene);

/// The scene a reader rebuilds: everything EncodeScene carries but the objects, with
/// `source` "world". The message must pass CheckSceneInfo.
Scene DecodeScene(const msg::SceneInfo& info);

/// Everything a SceneInfo carries, for an agent: DecodeScene's statics with the world's
/// digests, the object ids, each cell's reads and each robot's description. The message
/// must pass CheckSceneInfo.
ServedScene DecodeServedScene(const msg::SceneInfo& info);

/// Passes when DecodeScene may read `info`: a table, poses and shapes that convert, every
/// robot's description index in range; else says why not.
Check CheckSceneInfo(const msg::SceneInfo& info);

}  // namespace mrtmp::wire
