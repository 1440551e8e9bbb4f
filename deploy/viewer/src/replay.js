// The replay model: a run's trace (common/include/mrtmp/common/trace.h) turned into what
// the page draws at a time. No drawing here, so the rules stay in one place.

// Index of the last element of `sorted` (by .t) with t <= time, or -1.
export function lastAtOrBefore(sorted, time) {
  let lo = 0;
  let hi = sorted.length - 1;
  let found = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (sorted[mid].t <= time) {
      found = mid;
      lo = mid + 1;
    } else {
      hi = mid - 1;
    }
  }
  return found;
}

export class Replay {
  constructor(events) {
    this.events = events.slice().sort((a, b) => a.t - b.t);
    this.scene = this.events.find((e) => e.kind === 'scene');
    if (!this.scene) throw new Error('the trace has no scene event (was the world traced?)');
    const of = (kind) => this.events.filter((e) => e.kind === kind);
    this.frames = of('world');
    if (this.frames.length === 0) throw new Error('the trace has no world states');
    this.allocations = of('allocation');
    this.bids = of('bid');
    this.picked = of('picked');
    this.failed = of('failed');
    this.contacts = of('contact');
    this.log = this.events.filter((e) =>
      ['allocation', 'picked', 'failed', 'task', 'task_end', 'action', 'contact', 'round'].includes(
        e.kind));
    this.start = this.scene.t;
    this.end = Math.max(this.start, this.events[this.events.length - 1].t);
    this.targets = new Set(this.scene.scene.targets);
    // Simulated time of the frames, never going back (a restarted world resumes from its
    // journal, a little before where it stood).
    let sim = -Infinity;
    this.frameSim = this.frames.map((f) => (sim = Math.max(sim, f.sim_time)));
    this.simStart = this.frameSim[0];
    this.simEnd = this.frameSim[this.frameSim.length - 1];
  }

  duration() {
    return this.end - this.start;
  }

  simDuration() {
    return this.simEnd - this.simStart;
  }

  // The wall-clock time (a trace t) at which the world's simulated time reached `sim`: the
  // last frame at or before it; the end of the trace at the end of simulated time.
  wallAtSim(sim) {
    if (sim >= this.simEnd) return this.end;
    let lo = 0;
    let hi = this.frameSim.length - 1;
    let found = 0;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      if (this.frameSim[mid] <= sim) {
        found = mid;
        lo = mid + 1;
      } else {
        hi = mid - 1;
      }
    }
    return this.frames[found].t;
  }

  // What is to be drawn at `time` (s since the epoch, as the trace's t).
  at(time) {
    const k = Math.max(0, lastAtOrBefore(this.frames, time));
    const frame = this.frames[k];
    const a = lastAtOrBefore(this.allocations, time);
    const allocation = a >= 0 ? this.allocations[a] : null;
    const picked = new Set(this.picked.slice(0, lastAtOrBefore(this.picked, time) + 1)
      .map((e) => e.target));
    const failed = new Set(this.failed.slice(0, lastAtOrBefore(this.failed, time) + 1)
      .map((e) => e.target));
    // The obstacle selection behind each assignment: the assigned robot's bid for its
    // target in the allocation's round.
    const selections = [];
    const obstacles = new Set();
    if (allocation) {
      for (const item of allocation.assignments || []) {
        let bid = null;
        for (const b of this.bids) {
          if (b.t > time) break;
          if (b.round === allocation.round && b.robot === item.robot && b.target === item.target)
            bid = b;
        }
        // A bid without a triangle (its agent had no robot model to select with).
        if (!bid || !Array.isArray(bid.triangle) || bid.triangle.length !== 3) continue;
        selections.push({
          robot: item.robot,
          target: item.target,
          triangle: bid.triangle,
          inflation: bid.inflation,
          obstacles: bid.obstacles,
        });
        for (const o of bid.obstacles || []) obstacles.add(o);
      }
    }
    const objects = frame.objects.map((o) => ({
      ...o,
      colour: colourOf(o, this.targets.has(o.id), picked.has(o.id), failed.has(o.id),
        obstacles.has(o.id)),
    }));
    return {frameIndex: k, frame, allocation, selections, objects, picked, failed};
  }
}

// Colours by status; the legend of the page lists the same.
export const kColours = {
  target: '#d62728',
  picked: '#9467bd',
  failed: '#7f7f7f',
  obstacle: '#ff7f0e',
  held: '#2ca02c',
  safe: '#1f77b4',
  fallen: '#8c564b',
  other: '#c7c7c7',
};

export function colourOf(object, isTarget, isPicked, isFailed, isObstacle) {
  if (isTarget && isPicked) return 'picked';
  if (object.status === 'held') return 'held';
  if (object.status === 'fallen') return 'fallen';
  if (object.status === 'in_safe_region') return 'safe';
  if (isTarget) return isFailed ? 'failed' : 'target';
  if (isObstacle) return 'obstacle';
  return 'other';
}

// Poses are [x, y, z, qw, qx, qy, qz]; a transform is {p: [x,y,z], q: [w,x,y,z]}.
export function poseOf(a) {
  return {p: [a[0], a[1], a[2]], q: [a[3], a[4], a[5], a[6]]};
}

function qmul(a, b) {
  return [
    a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
    a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
    a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
    a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
  ];
}

function rotate(q, v) {
  const r = qmul(qmul(q, [0, v[0], v[1], v[2]]), [q[0], -q[1], -q[2], -q[3]]);
  return [r[1], r[2], r[3]];
}

export function compose(a, b) {
  const r = rotate(a.q, b.p);
  return {p: [a.p[0] + r[0], a.p[1] + r[1], a.p[2] + r[2]], q: qmul(a.q, b.q)};
}

function axisAngle(axis, angle) {
  const s = Math.sin(angle / 2);
  return [Math.cos(angle / 2), axis[0] * s, axis[1] * s, axis[2] * s];
}

// The pose of every link of `model` (the trace's kinematic tree) in the world, for joint
// values q, the base at `base`: the same rules as mrtmp::RobotModel::ForwardKinematics.
export function forwardKinematics(model, base, q) {
  const poses = new Array(model.links.length);
  model.links.forEach((link, i) => {
    if (link.parent < 0) {
      poses[i] = base;
      return;
    }
    const joint = model.joints[link.joint];
    let X = compose(poses[link.parent], poseOf(joint.pose));
    if (joint.type !== 'fixed' && joint.q_index >= 0) {
      const value = joint.multiplier * (q[joint.q_index] ?? 0) + joint.offset;
      if (joint.type === 'revolute') {
        X = compose(X, {p: [0, 0, 0], q: axisAngle(joint.axis, value)});
      } else {
        X = compose(X, {p: joint.axis.map((c) => c * value), q: [1, 0, 0, 0]});
      }
    }
    poses[i] = X;
  });
  return poses;
}
