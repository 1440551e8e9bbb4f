// mrtmp's replay viewer: draws a run's trace (embedded in the page by `mrtmp view`) in 3D
// and from above, with the allocation, the obstacle-selection triangles and a timeline.
//
// The page states what it draws in <pre id="mrtmp-status"> (JSON): the frame, the objects
// and arms drawn, so that a test (tests/system/viewer_test.cpp) can check a real browser's
// rendering. The timeline runs in the world's simulated time (arms move at their real
// speed; planning, which takes no simulated time, passes in an instant) or in wall-clock
// time (where the run's time went). URL parameters: ?scrub=F moves the timeline to
// fraction F in [0, 1] the way dragging it does; ?clock=wall; ?play=1 starts playing.
import * as THREE from 'three';
import {OrbitControls} from 'three/examples/jsm/controls/OrbitControls.js';

import {forwardKinematics, kColours, poseOf, Replay} from './replay.js';

const $ = (id) => document.getElementById(id);

function fail(message) {
  $('mrtmp-error').textContent = message;
  $('mrtmp-status').textContent = JSON.stringify({error: message});
  throw new Error(message);
}

function setPose(object3d, pose) {
  const {p, q} = poseOf(pose);
  object3d.position.set(p[0], p[1], p[2]);
  object3d.quaternion.set(q[1], q[2], q[3], q[0]);
}

function setTransform(object3d, X) {
  object3d.position.set(X.p[0], X.p[1], X.p[2]);
  object3d.quaternion.set(X.q[1], X.q[2], X.q[3], X.q[0]);
}

// A three.js mesh for a trace shape (box: full sides; cylinder: along z).
function shapeMesh(shape, material) {
  let geometry;
  if (shape.kind === 'box') {
    geometry = new THREE.BoxGeometry(shape.size[0], shape.size[1], shape.size[2]);
  } else if (shape.kind === 'cylinder') {
    geometry = new THREE.CylinderGeometry(shape.radius, shape.radius, shape.length, 24);
    geometry.rotateX(Math.PI / 2);  // three's cylinders stand along y
  } else {
    geometry = new THREE.SphereGeometry(shape.radius, 16, 12);
  }
  return new THREE.Mesh(geometry, material);
}

// The scene's tables (one per work cell; traces before work cells had one `table`).
function tablesOf(scene) {
  return scene.tables || [scene.table];
}

// The box (W, xy) holding every table's corners, grown by `margin` m.
function tablesBox(tables, margin) {
  const box = {x0: Infinity, x1: -Infinity, y0: Infinity, y1: -Infinity};
  for (const t of tables) {
    const {p, q} = poseOf(t.pose);
    const a = yaw(q);
    for (const [u, v] of [[1, 1], [1, -1], [-1, 1], [-1, -1]]) {
      const dx = u * t.size[0] / 2, dy = v * t.size[1] / 2;
      const x = p[0] + Math.cos(a) * dx - Math.sin(a) * dy;
      const y = p[1] + Math.sin(a) * dx + Math.cos(a) * dy;
      box.x0 = Math.min(box.x0, x - margin);
      box.x1 = Math.max(box.x1, x + margin);
      box.y0 = Math.min(box.y0, y - margin);
      box.y1 = Math.max(box.y1, y + margin);
    }
  }
  return box;
}

class View3d {
  constructor(canvas, replay) {
    this.renderer = new THREE.WebGLRenderer({canvas, antialias: true, preserveDrawingBuffer: true});
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color('#f4f4f4');
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.05, 50);
    this.camera.up.set(0, 0, 1);
    const tables = tablesOf(replay.scene.scene);
    const box = tablesBox(tables, 0);
    this.tableTop = poseOf(tables[0].pose).p[2];
    const centre = [(box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2, this.tableTop];
    // Back off with the extent of the tables, beyond that of one two-arm table.
    const k = Math.max(1, Math.max(box.x1 - box.x0, box.y1 - box.y0) / 2.4);
    this.camera.position.set(centre[0] - 1.6 * k, centre[1] - 1.9 * k, centre[2] + 1.5 * k);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(centre[0], centre[1], centre[2]);
    this.controls.update();
    this.controls.addEventListener('change', () => this.render());
    this.scene.add(new THREE.HemisphereLight('#ffffff', '#888888', 2.0));
    const sun = new THREE.DirectionalLight('#ffffff', 1.5);
    sun.position.set(1, -1, 3);
    this.scene.add(sun);

    // Each table: frame T at the centre of its top surface.
    for (const table of tables) {
      const top = new THREE.Group();
      setPose(top, table.pose);
      const slab = shapeMesh({kind: 'box', size: table.size},
        new THREE.MeshStandardMaterial({color: '#b5916b'}));
      slab.position.z = -table.size[2] / 2;
      top.add(slab);
      this.scene.add(top);
    }
    for (const region of replay.scene.scene.safe_regions) {
      const mark = new THREE.Mesh(new THREE.PlaneGeometry(region.size[0], region.size[1]),
        new THREE.MeshBasicMaterial({color: kColours.safe, transparent: true, opacity: 0.25}));
      setPose(mark, region.pose);
      mark.position.z += 0.001;
      this.scene.add(mark);
    }
    for (const f of replay.scene.scene.fixtures) {
      const m = shapeMesh(f.shape, new THREE.MeshStandardMaterial({color: '#555555'}));
      setPose(m, f.pose);
      this.scene.add(m);
    }
    this.objects = new Map();
    for (const o of replay.scene.scene.objects) {
      const m = shapeMesh(o.shape, new THREE.MeshStandardMaterial({color: kColours.other}));
      m.name = o.id;
      this.objects.set(o.id, m);
      this.scene.add(m);
    }
    // Each arm: its links' collision geometry, posed by forward kinematics.
    this.arms = new Map();
    const armMaterial = new THREE.MeshStandardMaterial({color: '#e8e8e8'});
    for (const robot of replay.scene.robots) {
      if (!robot.model) continue;
      const links = robot.model.links.map((link) => {
        const group = new THREE.Group();
        for (const g of link.collisions) {
          const m = shapeMesh(g, armMaterial);
          setPose(m, g.pose);
          group.add(m);
        }
        this.scene.add(group);
        return group;
      });
      this.arms.set(robot.id, {robot, links});
    }
    this.triangles = new THREE.Group();
    this.scene.add(this.triangles);
  }

  resize(width, height) {
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / Math.max(1, height);
    this.camera.updateProjectionMatrix();
  }

  show(state) {
    for (const o of state.objects) {
      const m = this.objects.get(o.id);
      if (!m) continue;
      setPose(m, o.pose);
      m.material.color.set(kColours[o.colour]);
    }
    const drawn = [];
    for (const r of state.frame.robots) {
      const arm = this.arms.get(r.id);
      if (!arm) continue;
      const poses = forwardKinematics(arm.robot.model, poseOf(arm.robot.base), r.joints);
      poses.forEach((X, i) => setTransform(arm.links[i], X));
      const last = poses[poses.length - 1];
      drawn.push({id: r.id, links: poses.length, tip: last.p.map((v) => +v.toFixed(3))});
    }
    for (const line of this.triangles.children) {
      line.geometry.dispose();
      line.material.dispose();
    }
    this.triangles.clear();
    for (const s of state.selections) {
      const points = s.triangle.concat([s.triangle[0]]).map(
        (p) => new THREE.Vector3(p[0], p[1], this.tableTop + 0.002));
      this.triangles.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(points),
        new THREE.LineBasicMaterial({color: kColours.obstacle})));
    }
    this.render();
    return drawn;
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }
}

// The table from above, in 2D: footprints, arms' links as segments, triangles.
class TopView {
  constructor(canvas, replay) {
    this.canvas = canvas;
    this.replay = replay;
    // Square, about the tables, with room for the arms and safe regions.
    const b = tablesBox(tablesOf(replay.scene.scene), 0.7);
    const half = Math.max(b.x1 - b.x0, b.y1 - b.y0) / 2;
    const cx = (b.x0 + b.x1) / 2, cy = (b.y0 + b.y1) / 2;
    this.box = {x0: cx - half, x1: cx + half, y0: cy - half, y1: cy + half};
  }

  show(state) {
    const ctx = this.canvas.getContext('2d');
    const {width, height} = this.canvas;
    const scale = Math.min(width / (this.box.x1 - this.box.x0), height / (this.box.y1 - this.box.y0));
    const X = (x) => (x - this.box.x0) * scale;
    const Y = (y) => height - (y - this.box.y0) * scale;
    ctx.clearRect(0, 0, width, height);
    ctx.fillStyle = '#f4f4f4';
    ctx.fillRect(0, 0, width, height);
    for (const table of tablesOf(this.replay.scene.scene)) {
      const tp = poseOf(table.pose);
      ctx.save();
      ctx.translate(X(tp.p[0]), Y(tp.p[1]));
      ctx.rotate(-yaw(tp.q));
      ctx.fillStyle = '#d9c2a7';
      ctx.fillRect(-table.size[0] / 2 * scale, -table.size[1] / 2 * scale, table.size[0] * scale,
        table.size[1] * scale);
      ctx.restore();
    }
    for (const region of this.replay.scene.scene.safe_regions) {
      const rp = poseOf(region.pose);
      ctx.save();
      ctx.translate(X(rp.p[0]), Y(rp.p[1]));
      ctx.rotate(-yaw(rp.q));
      ctx.strokeStyle = kColours.safe;
      ctx.strokeRect(-region.size[0] / 2 * scale, -region.size[1] / 2 * scale,
        region.size[0] * scale, region.size[1] * scale);
      ctx.restore();
    }
    const shapes = new Map(this.replay.scene.scene.objects.map((o) => [o.id, o.shape]));
    for (const o of state.objects) {
      const p = poseOf(o.pose);
      const shape = shapes.get(o.id);
      ctx.save();
      ctx.translate(X(p.p[0]), Y(p.p[1]));
      ctx.rotate(-yaw(p.q));
      ctx.fillStyle = kColours[o.colour];
      ctx.strokeStyle = '#333333';
      if (shape && shape.kind === 'box') {
        const w = shape.size[0] * scale;
        const h = shape.size[1] * scale;
        ctx.fillRect(-w / 2, -h / 2, w, h);
        ctx.strokeRect(-w / 2, -h / 2, w, h);
      } else {
        ctx.beginPath();
        ctx.arc(0, 0, (shape ? shape.radius : 0.02) * scale, 0, 2 * Math.PI);
        ctx.fill();
        ctx.stroke();
      }
      ctx.restore();
    }
    for (const s of state.selections) {
      ctx.strokeStyle = kColours.obstacle;
      ctx.lineWidth = 2;
      ctx.beginPath();
      s.triangle.forEach((p, i) => (i ? ctx.lineTo(X(p[0]), Y(p[1])) : ctx.moveTo(X(p[0]), Y(p[1]))));
      ctx.closePath();
      ctx.stroke();
      ctx.lineWidth = 1;
    }
    for (const r of state.frame.robots) {
      const robot = this.replay.scene.robots.find((x) => x.id === r.id);
      if (!robot || !robot.model) continue;
      const poses = forwardKinematics(robot.model, poseOf(robot.base), r.joints);
      ctx.strokeStyle = '#222222';
      ctx.lineWidth = 3;
      ctx.beginPath();
      robot.model.links.forEach((link, i) => {
        if (link.parent < 0) return;
        const a = poses[link.parent].p;
        const b = poses[i].p;
        ctx.moveTo(X(a[0]), Y(a[1]));
        ctx.lineTo(X(b[0]), Y(b[1]));
      });
      ctx.stroke();
      ctx.lineWidth = 1;
      ctx.fillStyle = '#222222';
      const base = poseOf(robot.base).p;
      ctx.fillText(r.id, X(base[0]) + 6, Y(base[1]) - 6);
    }
  }
}

function yaw(q) {
  const [w, x, y, z] = q;
  return Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
}

function describe(e) {
  switch (e.kind) {
    case 'round':
      return `round ${e.round}: targets ${e.targets.join(', ')}`;
    case 'allocation':
      return `allocation ${e.epoch}: ` +
        (e.assignments || []).map((a) => `${a.target} → ${a.robot}`).join(', ');
    case 'picked':
      return `${e.robot} picked ${e.target} (${e.rearranged.length} re-arranged)`;
    case 'failed':
      return `${e.robot} could not pick ${e.target}: ${e.reason}`;
    case 'task':
      return `${e.source}: ${e.task} ${e.target}`;
    case 'task_end':
      return `${e.source}: ${e.target} ${e.success ? 'done' : 'failed: ' + e.reason}`;
    case 'action':
      return `${e.source}: ${e.what}`;
    case 'contact':
      return `contact ${e.body_a} / ${e.body_b}`;
    default:
      return e.kind;
  }
}

function main() {
  let events;
  try {
    events = JSON.parse($('mrtmp-trace').textContent);
  } catch (e) {
    fail(`the embedded trace does not parse: ${e.message}`);
  }
  let replay;
  try {
    replay = new Replay(events);
  } catch (e) {
    fail(e.message);
  }
  $('mrtmp-title').textContent =
    `${replay.scene.scene.name}: ${replay.scene.robots.length} arms, ` +
    `${replay.scene.scene.objects.length} objects, targets ${replay.scene.scene.targets.join(', ')}`;
  const legend = $('mrtmp-legend');
  for (const [name, colour] of Object.entries(kColours)) {
    const item = document.createElement('span');
    item.innerHTML = `<i style="background:${colour}"></i>${name}`;
    legend.appendChild(item);
  }
  let view3d = null;
  let webglError = '';
  try {
    view3d = new View3d($('mrtmp-3d'), replay);
  } catch (e) {
    webglError = `3D view unavailable: ${e.message}`;
    $('mrtmp-error').textContent = webglError;
  }
  const top = new TopView($('mrtmp-top'), replay);
  const slider = $('mrtmp-time');
  const label = $('mrtmp-clock');
  const allocation = $('mrtmp-allocation');
  const log = $('mrtmp-log');
  let playing = false;
  let lastTick = 0;
  const speed = $('mrtmp-speed');

  const layout = () => {
    const c = $('mrtmp-3d');
    if (view3d) view3d.resize(c.clientWidth, c.clientHeight);
  };

  const clock = $('mrtmp-clock-kind');
  const simulated = () => clock.value === 'sim';
  const span = () => (simulated() ? replay.simDuration() : replay.duration());
  const draw = () => {
    const f = position / +slider.max;
    const time = simulated() ? replay.wallAtSim(replay.simStart + f * replay.simDuration())
      : replay.start + f * replay.duration();
    const state = replay.at(time);
    const arms = view3d ? view3d.show(state) : [];
    top.show(state);
    label.textContent = `sim ${state.frame.sim_time.toFixed(1)} s of ${replay.simEnd.toFixed(1)}` +
      ` · wall ${(time - replay.start).toFixed(1)} s of ${replay.duration().toFixed(1)}` +
      ` · picked ${state.picked.size} of ${replay.targets.size}`;
    allocation.innerHTML = '';
    if (state.allocation) {
      for (const a of state.allocation.assignments || []) {
        const row = document.createElement('li');
        const s = state.selections.find((x) => x.robot === a.robot && x.target === a.target);
        row.textContent = `${a.target} → ${a.robot}` +
          (s ? ` (obstacles: ${(s.obstacles || []).join(', ') || 'none'})` : '') +
          (state.picked.has(a.target) ? ' ✓' : '');
        allocation.appendChild(row);
      }
    }
    const recent = replay.log.filter((e) => e.t <= time).slice(-12);
    log.textContent = recent.map((e) => `${(e.t - replay.start).toFixed(1)} s  ${describe(e)}`)
      .join('\n');
    $('mrtmp-status').textContent = JSON.stringify({
      frame: state.frameIndex,
      frames: replay.frames.length,
      time: +(time - replay.start).toFixed(3),
      clock: clock.value,
      sim_time: state.frame.sim_time,
      webgl: view3d !== null,
      error: webglError,
      objects: state.objects.map((o) => ({
        id: o.id,
        status: o.status,
        colour: o.colour,
        position: poseOf(o.pose).p.map((v) => +v.toFixed(3)),
      })),
      arms: view3d ? arms : state.frame.robots.map((r) => ({id: r.id})),
      selections: state.selections.length,
      picked: [...state.picked],
    });
  };

  let position = 0;
  clock.addEventListener('change', draw);
  slider.addEventListener('input', () => {
    position = +slider.value;
    draw();
  });
  $('mrtmp-play').addEventListener('click', () => {
    playing = !playing;
    if (playing && position >= +slider.max) position = 0;
    slider.value = position;
    $('mrtmp-play').textContent = playing ? 'pause' : 'play';
    lastTick = performance.now();
  });
  const tick = (now) => {
    if (playing) {
      // The position is kept here, not in the slider, which may round what it is given.
      const dt = (now - lastTick) / 1000;
      position = Math.min(+slider.max, position + (dt * +speed.value / Math.max(1e-3,
        span())) * +slider.max);
      slider.value = position;
      if (position >= +slider.max) {
        playing = false;
        $('mrtmp-play').textContent = 'play';
      }
      draw();
    }
    lastTick = now;
    requestAnimationFrame(tick);
  };
  window.addEventListener('resize', () => {
    layout();
    draw();
  });
  layout();
  const params = new URLSearchParams(window.location.search);
  if (params.get('clock') === 'wall') clock.value = 'wall';
  if (params.has('scrub')) {
    const f = Math.min(1, Math.max(0, parseFloat(params.get('scrub')) || 0));
    slider.value = f * slider.max;
    slider.dispatchEvent(new Event('input'));
  } else {
    draw();
  }
  if (params.get('play') === '1') $('mrtmp-play').click();
  requestAnimationFrame(tick);
}

main();
