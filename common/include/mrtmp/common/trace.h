#pragma once

/// @file
/// A run's trace: what happened, as JSON lines that a replay viewer (`mrtmp view`) draws.
///
/// Every process of a run appends its own events to its own file (option --trace); the
/// launcher merges the files by time into `<run dir>/trace.jsonl` when the run ends. An
/// event is one JSON object on one line with at least
///   - `t`: wall-clock time, s since the Unix epoch (the processes of a run share a clock,
///     or NTP keeps theirs close; events of one source keep their order);
///   - `source`: who wrote it ("world", "allocator", or the robot id of an agent);
///   - `kind`: what it is.
/// Kinds and their fields, by the role that writes them:
///   - world: `scene` at every start (`scene`: tables, objects, fixtures, safe regions,
///     targets; `robots`: base, initial joints and kinematic tree of each arm, see
///     TraceScene); `world` at the trace rate (`sim_time`, `version`, `objects`: id, pose,
///     status, held_by; `robots`: id, joints, gripper, held); `contact` (robot, body_a,
///     body_b, sim_time, depth, position);
///   - allocator: `round` (round, targets, robots); `bid` (a robot's obstacle selection:
///     round, robot, target, feasible, alpha, beta, triangle as three xy points,
///     inflation, obstacles, reason); `allocation` (round, epoch, mode, assignments:
///     target, robot, order, rearrangements, utility, helpers; unallocatable); `picked`
///     (robot, target, rearranged); `failed` (robot, target, reason);
///   - agent: `task` (task: pick or clear for, target, objects); `action` (a step of the
///     task loop: target, what, depth, removed); `plan` (a motion sent to the world:
///     started, duration, held, held_after, waypoints, outcome, reason, sim_seconds);
///     `task_end` (target, success, stopped, reason, depth, removed).
/// Readers skip kinds they do not know.

#include <atomic>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mrtmp/common/geometry.h"
#include "mrtmp/common/robot_model.h"
#include "mrtmp/common/scene.h"

namespace mrtmp {

/// Appends events to one process's trace file. Thread-safe. A trace never stops a run: a
/// failed write is logged once and the trace goes quiet.
class TraceWriter {
 public:
  /// A writer that writes nothing.
  TraceWriter() = default;
  /// Opens `path` for appending (a restarted process goes on in the same file). An empty
  /// path gives a writer that writes nothing. Throws ConfigError naming the file when it
  /// cannot be opened.
  TraceWriter(const std::string& path, std::string source);
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  bool enabled() const { return fd_.load() >= 0; }
  /// Writes `event` with its `t`, `source` and `kind`, as one line (one write(2), so a
  /// kill leaves whole lines, at most one cut off at the end).
  void Write(const std::string& kind, nlohmann::json event);

 private:
  std::string source_;
  std::mutex mutex_;  // serialises writes and the close after a failure
  std::atomic<int> fd_{-1};
};

/// What MergeTraces did.
struct TraceMerge {
  std::size_t events = 0;
  /// Lines that were not a JSON object with a numeric `t` (a write cut off by a kill),
  /// left out.
  std::size_t skipped = 0;
};

/// Merges per-process traces into `output` (written atomically), ordered by `t`; events
/// with equal `t` keep their input order. Missing inputs are ignored. Throws
/// std::runtime_error when the output cannot be written.
TraceMerge MergeTraces(const std::vector<std::string>& inputs, const std::string& output);

/// Reads a trace: every event, in file order. Throws ConfigError naming the file and line
/// when a line is not a JSON object with numeric `t` and string `source` and `kind`.
std::vector<nlohmann::json> ReadTrace(const std::string& path);

/// Wall-clock time, s since the Unix epoch.
double TraceNow();

/// A value rounded to 1e-5 (10 um, 1e-5 rad): what a replay needs, a third of the digits.
double TraceRound(double value);
nlohmann::json TraceRounded(const std::vector<double>& values);

/// A pose as [x, y, z, qw, qx, qy, qz], rounded (TraceRound).
nlohmann::json TracePose(const Pose& X);

/// The fields of a `scene` event: `scene` (name, tables (id, pose, size), objects, fixtures, safe
/// regions, targets) and `robots`: per robot of the scene its id, base pose, initial joints and
/// kinematic tree from `models` (one per scene robot, same order): links (name, parent,
/// collision geometry in the link frame) and joints (name, type, parent and child link,
/// frame in the parent link, axis, which joint value drives it).
nlohmann::json TraceScene(const Scene& scene, const std::vector<const RobotModel*>& models);

}  // namespace mrtmp
