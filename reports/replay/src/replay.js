// The 3-D replay page of `sepsim report` (replay.html): draws the scene data that the report
// wrote into replay_data.js (window.SEPSIM_REPLAY_DATA, reports/report_replay.py) with
// three.js. Bundled with three.js into one file (replay.js) by scripts/setup.sh; the page
// loads it as a classic script, so it works from file:// with no server and no network.
//
// Frames: the world is the data's north-east-down frame (x north, y east, z down), so the
// camera's up is −z. In the core-relative views the world is drawn in the core's body axes
// (the core stays put, as in the papers' stills); in the inertial view it follows the
// core's CG. Lengths are metres; the page shows them in the run's unit.
//
// window.sepsimReplay is the page's state for a test or a console: ready, time, setTime(t),
// preset(name), state() (what the scene graph holds and shows), project(body, point).
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { RoundedBoxGeometry } from "three/examples/jsm/geometries/RoundedBoxGeometry.js";

const D = window.SEPSIM_REPLAY_DATA;
const view = document.getElementById("view");

function fail(msg) {
  view.innerHTML = "<div style='padding:2em'>" + msg + "</div>";
  window.sepsimReplay = { ready: false, error: msg };
}

if (!D) {
  fail("No scene data: replay_data.js is missing beside replay.html (sepsim report writes it).");
} else {
  try {
    start();
  } catch (e) {
    fail("The replay could not start: " + e.message);
    throw e;
  }
}

function start() {
  const T = D.t;
  const N = T.length;
  const t0 = T[0];
  const t1 = T[N - 1];
  const lf = D.length_factor || 1;
  const lu = D.length_unit || "m";
  const UP = new THREE.Vector3(0, 0, -1);

  view.innerHTML = "";
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setClearColor(0xffffff, 1);
  view.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  const world = new THREE.Group(); // the data's world frame; moved for the core-relative views
  world.name = "world";
  world.matrixAutoUpdate = false;
  scene.add(world);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x666666, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.4);
  sun.position.set(0.3, 0.5, -1);
  scene.add(sun);

  // Size of the scene: the largest outline extent (for glyphs, camera distances).
  let size = 1;
  for (const b of D.bodies)
    for (const p of b.outline) {
      const pts = p.type === "capsule" || p.type === "frustum" ? [p.from, p.to] : [p.center];
      for (const q of pts) size = Math.max(size, Math.hypot(...q) * 2);
    }
  // Extent of the core-relative motion, for the preset camera distance.
  const box = new THREE.Box3(new THREE.Vector3(-size / 2, -size / 2, -size / 2), new THREE.Vector3(size / 2, size / 2, size / 2));
  for (const b of D.bodies)
    for (let i = 0; i < b.relative.length; i += 3)
      box.expandByPoint(new THREE.Vector3(b.relative[i], b.relative[i + 1], b.relative[i + 2]));
  const reach = box.getSize(new THREE.Vector3()).length() / 2 + size / 4;
  let radial = 0; // distance from the core's axis, for the end view
  for (const b of D.bodies)
    for (let i = 0; i < b.relative.length; i += 3) radial = Math.max(radial, Math.hypot(b.relative[i + 1], b.relative[i + 2]));
  for (const b of D.bodies)
    for (const p of b.outline) radial = Math.max(radial, (p.radius || p.radius_from || 0) * 2);
  const middle = box.getCenter(new THREE.Vector3());
  const camera = new THREE.PerspectiveCamera(30, 1, size * 0.01, size * 1000);
  camera.up.copy(UP);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;
  controls.screenSpacePanning = true;

  function resize() {
    const w = view.clientWidth || 800;
    const h = view.clientHeight || 500;
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    dirty = true;
  }

  // ---- bodies
  const v3 = (a) => new THREE.Vector3(a[0], a[1], a[2]);
  const yAxis = new THREE.Vector3(0, 1, 0);
  function alongSegment(mesh, a, b) {
    const d = b.clone().sub(a);
    mesh.position.copy(a).add(b).multiplyScalar(0.5);
    if (d.length() > 0) mesh.quaternion.setFromUnitVectors(yAxis, d.normalize());
  }
  function eulerQ(e) {
    return new THREE.Quaternion().setFromEuler(new THREE.Euler(e[0], e[1], e[2], "ZYX"));
  }
  function primitiveMesh(p, material) {
    let m;
    if (p.type === "capsule") {
      const a = v3(p.from), b = v3(p.to);
      const len = a.distanceTo(b);
      m = new THREE.Mesh(len > 0 ? new THREE.CapsuleGeometry(p.radius, len, 8, 32)
        : new THREE.SphereGeometry(p.radius, 32, 16), material);
      alongSegment(m, a, b);
    } else if (p.type === "frustum") {
      const a = v3(p.from), b = v3(p.to);
      m = new THREE.Mesh(new THREE.CylinderGeometry(p.radius_to, p.radius_from, a.distanceTo(b), 32), material);
      alongSegment(m, a, b);
    } else if (p.type === "ellipsoid") {
      m = new THREE.Mesh(new THREE.SphereGeometry(1, 32, 16), material);
      m.scale.set(p.semi_axes[0], p.semi_axes[1], p.semi_axes[2]);
      m.position.copy(v3(p.center));
      m.quaternion.copy(eulerQ(p.euler));
    } else if (p.type === "box") {
      const h = p.half_extents;
      m = new THREE.Mesh(p.rounding > 0 ? new RoundedBoxGeometry(2 * h[0], 2 * h[1], 2 * h[2], 3, p.rounding)
        : new THREE.BoxGeometry(2 * h[0], 2 * h[1], 2 * h[2]), material);
      m.position.copy(v3(p.center));
      m.quaternion.copy(eulerQ(p.euler));
    }
    if (m) m.userData.primitive = p;
    return m;
  }
  function textSprite(text, color) {
    const c = document.createElement("canvas");
    const ctx = c.getContext("2d");
    ctx.font = "bold 28px sans-serif";
    c.width = Math.ceil(ctx.measureText(text).width) + 12;
    c.height = 36;
    ctx.font = "bold 28px sans-serif";
    ctx.fillStyle = "rgba(255,255,255,0.7)";
    ctx.fillRect(0, 0, c.width, c.height);
    ctx.fillStyle = color;
    ctx.fillText(text, 6, 28);
    const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(c), depthTest: false, sizeAttenuation: false }));
    s.userData.aspect = c.width / c.height;
    s.renderOrder = 10;
    return s;
  }
  const glyph = Math.max(size, reach * 0.6); // scale of labels and markers when outlines are small or absent
  const labelScale = 0.02; // of the view's height (the labels keep their size on the screen)
  function setLabelSize(s, k = 1) {
    s.scale.set(labelScale * k * s.userData.aspect, labelScale * k, 1);
  }

  const bodies = [];
  const byName = {};
  for (const b of D.bodies) {
    const g = new THREE.Group();
    g.name = "body:" + b.name;
    g.userData = { kind: "body", body: b.name };
    const mat = new THREE.MeshLambertMaterial({ color: b.color });
    for (const p of b.outline) {
      const m = primitiveMesh(p, mat);
      if (m) g.add(m);
    }
    if (!b.outline.length) { // no outline: a ball at the CG and the body axes
      const ball = new THREE.Mesh(new THREE.SphereGeometry(glyph * 0.02, 16, 8), mat);
      ball.name = "cg";
      g.add(ball);
      const ax = new THREE.AxesHelper(glyph * 0.12);
      ax.name = "axes";
      g.add(ax);
    }
    for (const p of b.points) {
      const m = new THREE.Mesh(p.kind === "pilot" ? new THREE.OctahedronGeometry(size * 0.012)
        : new THREE.SphereGeometry(size * 0.007, 12, 8),
        new THREE.MeshBasicMaterial({ color: p.kind === "pilot" ? 0x0000ff : 0x000000 }));
      m.position.copy(v3(p.p));
      m.name = (p.kind === "pilot" ? "pilot:" : "point:") + b.name + "." + p.name;
      g.add(m);
    }
    const plumes = [];
    for (const p of b.plumes) {
      const r1 = p.exit_radius + p.length * Math.tan(p.half_angle);
      const m = new THREE.Mesh(new THREE.CylinderGeometry(r1, p.exit_radius, p.length, 32, 1, true),
        new THREE.MeshBasicMaterial({ color: 0xff8c00, transparent: true, opacity: 0.25, side: THREE.DoubleSide,
          depthWrite: false }));
      const a = v3(p.exit);
      alongSegment(m, a, a.clone().add(v3(p.direction).multiplyScalar(p.length)));
      m.name = "plume:" + b.name + "." + p.name;
      m.userData.kind = "plume";
      g.add(m);
      plumes.push(m);
    }
    const label = textSprite(b.name, b.color);
    setLabelSize(label);
    label.name = "label:" + b.name;
    scene.add(label);
    world.add(g);
    const rec = { data: b, group: g, plumes, label, trail: null, trailWorld: null };
    bodies.push(rec);
    byName[b.name] = rec;
  }
  const core = byName[D.core] || bodies[0];

  // ---- joints: the pivot on the parent, the pivot on the child, the link between them and
  // the hinge axis (a short rod along y of the parent joint axes).
  const joints = [];
  for (const j of D.joints) {
    const g = new THREE.Group();
    g.name = "joint:" + j.name;
    g.userData = { kind: "joint", joint: j.name };
    // Drawn over the bodies (the pivots are on or inside their outlines).
    const mat = new THREE.MeshBasicMaterial({ color: 0xffb000, depthTest: false });
    const rod = new THREE.Mesh(new THREE.CylinderGeometry(1, 1, 1, 12), mat);
    rod.name = "link";
    const axis = new THREE.Mesh(new THREE.CylinderGeometry(size * 0.008, size * 0.008, size * 0.14, 12), mat);
    axis.name = "hinge_axis";
    const ball = new THREE.Mesh(new THREE.SphereGeometry(size * 0.015, 12, 8), mat);
    for (const m of [rod, axis, ball]) m.renderOrder = 8;
    g.add(rod, axis, ball);
    world.add(g);
    joints.push({ data: j, group: g, rod, axis, ball });
  }

  // ---- trails: each body's CG, core-relative (core axes) and in the world frame.
  function lineOf(arr, color, opacity = 1) {
    const geo = new THREE.BufferGeometry();
    geo.setAttribute("position", new THREE.BufferAttribute(new Float32Array(arr), 3));
    return new THREE.Line(geo, new THREE.LineBasicMaterial({ color, transparent: opacity < 1, opacity }));
  }
  const relRoot = new THREE.Group(); // drawn in core axes: parented to the core's group
  relRoot.name = "trails_core_relative";
  core.group.add(relRoot);
  const worldTrails = new THREE.Group();
  worldTrails.name = "trails_world";
  world.add(worldTrails);
  for (const r of bodies) {
    if (r !== core) {
      r.trail = lineOf(r.data.relative, r.data.color);
      relRoot.add(r.trail);
    }
    r.trailWorld = lineOf(r.data.position, r.data.color);
    worldTrails.add(r.trailWorld);
  }
  // The other runs of a sweep (the "spaghetti"): core-relative trails, the selected one bold.
  const spaghetti = [];
  if (D.runs) {
    D.runs.forEach((run, i) => {
      const g = new THREE.Group();
      g.name = "run:" + i;
      g.userData = { kind: "run", label: run.label };
      for (const [b, arr] of Object.entries(run.trails)) {
        const c = byName[b] ? byName[b].data.color : "#888888";
        g.add(lineOf(arr, c, 0.35));
      }
      relRoot.add(g);
      spaghetti.push(g);
    });
  }

  // ---- closest approach: the segment between the nearest points of the pair whose
  // recorded clearance is smallest now, and its distance.
  const closest = new THREE.Group();
  closest.name = "closest_approach";
  const closestLine = lineOf([0, 0, 0, 0, 0, 0], 0xff00ff);
  closestLine.material.depthTest = false;
  closestLine.renderOrder = 9;
  closest.add(closestLine);
  world.add(closest);
  let closestLabel = null;
  let closestText = "";

  // Surface samples of a primitive (body axes) as "core + radius" for the distance search:
  // a capsule is its segment plus its radius (exact); the other kinds are point clouds.
  function distanceShape(p) {
    if (p.type === "capsule") return { seg: [v3(p.from), v3(p.to)], r: p.radius };
    const m = primitiveMesh(p, null);
    m.updateMatrix();
    const pos = m.geometry.getAttribute("position");
    const pts = [];
    for (let i = 0; i < pos.count; i += 1) pts.push(new THREE.Vector3().fromBufferAttribute(pos, i).applyMatrix4(m.matrix));
    m.geometry.dispose();
    return { pts, r: 0 };
  }
  for (const r of bodies) r.shapes = r.data.outline.map(distanceShape);

  function closestOnSegments(p1, q1, p2, q2) {
    // Closest points of segments p1q1 and p2q2 (Ericson, Real-Time Collision Detection 5.1.9).
    const d1 = q1.clone().sub(p1), d2 = q2.clone().sub(p2), r = p1.clone().sub(p2);
    const a = d1.dot(d1), e = d2.dot(d2), f = d2.dot(r);
    let s = 0, t = 0;
    if (a <= 1e-12 && e <= 1e-12) return [p1.clone(), p2.clone()];
    if (a <= 1e-12) t = THREE.MathUtils.clamp(f / e, 0, 1);
    else {
      const c = d1.dot(r);
      if (e <= 1e-12) s = THREE.MathUtils.clamp(-c / a, 0, 1);
      else {
        const b = d1.dot(d2), den = a * e - b * b;
        s = den > 1e-12 ? THREE.MathUtils.clamp((b * f - c * e) / den, 0, 1) : 0;
        t = (b * s + f) / e;
        if (t < 0) { t = 0; s = THREE.MathUtils.clamp(-c / a, 0, 1); }
        else if (t > 1) { t = 1; s = THREE.MathUtils.clamp((b - c) / a, 0, 1); }
      }
    }
    return [p1.clone().addScaledVector(d1, s), p2.clone().addScaledVector(d2, t)];
  }
  function worldShape(sh, M) {
    return sh.seg ? { seg: sh.seg.map((p) => p.clone().applyMatrix4(M)), r: sh.r }
      : { pts: sh.pts.map((p) => p.clone().applyMatrix4(M)), r: 0 };
  }
  function nearest(A, B) {
    // Nearest points between two shapes in the world frame: [pa, pb, distance].
    const segs = (S) => (S.seg ? [S.seg] : S.pts.map((p) => [p, p]));
    let best = [null, null, Infinity];
    for (const sa of segs(A))
      for (const sb of segs(B)) {
        const [pa, pb] = closestOnSegments(sa[0], sa[1], sb[0], sb[1]);
        const d = pa.distanceTo(pb);
        if (d < best[2]) best = [pa, pb, d];
      }
    const [pa, pb, d] = best;
    const u = pb.clone().sub(pa);
    if (d > 1e-9) u.divideScalar(d);
    return [pa.clone().addScaledVector(u, A.r), pb.clone().addScaledVector(u, -B.r), d - A.r - B.r];
  }

  // ---- interpolation
  let k = 0; // sample interval [k, k+1] holding the current time
  function locate(t) {
    if (t <= T[0]) return [0, 0];
    if (t >= T[N - 1]) return [N - 1, 0];
    let lo = 0, hi = N - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (T[mid] <= t) lo = mid;
      else hi = mid;
    }
    const dt = T[lo + 1] - T[lo];
    return [lo, dt > 0 ? (t - T[lo]) / dt : 0];
  }
  const qa = new THREE.Quaternion(), qb = new THREE.Quaternion();
  function poseAt(b, i, f) {
    const P = b.position, Q = b.quaternion;
    const j = Math.min(i + 1, N - 1);
    const p = new THREE.Vector3(P[3 * i], P[3 * i + 1], P[3 * i + 2]);
    p.lerp(new THREE.Vector3(P[3 * j], P[3 * j + 1], P[3 * j + 2]), f);
    // The data's quaternions have 6 decimals: normalised, so that the poses are rotations.
    qa.set(Q[4 * i + 1], Q[4 * i + 2], Q[4 * i + 3], Q[4 * i]).normalize();
    qb.set(Q[4 * j + 1], Q[4 * j + 2], Q[4 * j + 3], Q[4 * j]).normalize();
    return [p, qa.clone().slerp(qb, f)];
  }
  // Discrete states (thrust on, joint held) are those of the last sample at or before t, so
  // a change shows from its event time on (the run writes a sample on each side of an event).
  function lastAtOrBefore(t) {
    if (t < T[0]) return 0;
    let lo = 0, hi = N - 1;
    if (t >= T[N - 1]) return N - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (T[mid] <= t) lo = mid;
      else hi = mid;
    }
    while (lo + 1 < N && T[lo + 1] <= t) lo += 1;
    return lo;
  }

  // ---- cameras
  let mode = "side";
  const coreMatrix = new THREE.Matrix4();
  function presetCamera(name) {
    mode = name;
    const d = reach * 4.2;
    // Core-relative views look at the middle of the motion; the end view along the core's
    // axis through its CG (so the clock positions are around the picture's centre).
    const target = name === "side" || name === "top" ? middle.clone() : new THREE.Vector3(0, 0, 0);
    if (name === "end") target.set(0, 0, 0);
    let eye;
    if (name === "side") { eye = new THREE.Vector3(0, d, 0); camera.up.set(0, 0, -1); }
    // The end view frames the cluster around the core's axis (a body that drifts far aft
    // later may pass the camera: zoom out with the wheel).
    else if (name === "end") { eye = new THREE.Vector3(-(size / 2 + radial * 4.5), 0, 0); camera.up.set(0, 0, -1); }
    else if (name === "top") { eye = new THREE.Vector3(0, 0, -d); camera.up.set(1, 0, 0); }
    else { eye = new THREE.Vector3(-d * 0.7, d * 0.7, -d * 0.45); camera.up.set(0, 0, -1); }
    eye.add(target);
    camera.position.copy(eye);
    controls.target.copy(target);
    camera.lookAt(target);
    controls.update();
    lastCoreWorld = null;
    for (const btn of document.querySelectorAll("[data-preset]")) btn.style.fontWeight = btn.dataset.preset === name ? "bold" : "";
    dirty = true;
  }
  let lastCoreWorld = null;

  // ---- the frame at time t
  let time = t0;
  let dirty = true;
  let frame = 0;
  const shown = { plumes: {}, joints: {} };
  function apply(t) {
    const [i, f] = locate(t);
    k = i;
    const s = lastAtOrBefore(t);
    const [pc, qc] = poseAt(core.data, i, f);
    // The world group's matrix: identity (inertial) or the inverse of the core's pose.
    if (mode === "inertial") {
      world.matrix.identity();
      // Follow the core's CG: the camera and its target move with it.
      if (lastCoreWorld) {
        const dp = pc.clone().sub(lastCoreWorld);
        camera.position.add(dp);
        controls.target.add(dp);
      } else {
        camera.position.add(pc);
        controls.target.add(pc);
      }
      lastCoreWorld = pc.clone();
      controls.update();
    } else {
      coreMatrix.compose(pc, qc, new THREE.Vector3(1, 1, 1));
      world.matrix.copy(coreMatrix).invert();
    }
    world.matrixWorldNeedsUpdate = true;
    for (const r of bodies) {
      const [p, q] = poseAt(r.data, i, f);
      r.group.position.copy(p);
      r.group.quaternion.copy(q);
      for (const [n, m] of r.plumes.entries()) {
        m.visible = plumesOn && r.data.thrust[s] > 0;
        shown.plumes[r.data.name + "." + r.data.plumes[n].name] = m.visible;
      }
      if (r.trail) r.trail.geometry.setDrawRange(0, s + 1);
      r.trailWorld.geometry.setDrawRange(0, s + 1);
      r.trail && (r.trail.visible = trailsOn && mode !== "inertial");
      r.trailWorld.visible = trailsOn && mode === "inertial";
    }
    for (const g of spaghetti) g.visible = mode !== "inertial";
    scene.updateMatrixWorld(true);
    for (const r of bodies) {
      r.label.visible = labelsOn;
      const top = new THREE.Vector3(0, 0, 0).applyMatrix4(r.group.matrixWorld);
      r.label.position.copy(top).addScaledVector(camera.up, glyph * 0.08);
    }
    for (const jr of joints) {
      const j = jr.data;
      const held = j.held[s] === 1;
      jr.group.visible = held;
      shown.joints[j.name] = held;
      const P = byName[j.parent].group, C = byName[j.child].group;
      const a = v3(j.parent_point).applyMatrix4(P.matrix);
      const b = v3(j.child_point).applyMatrix4(C.matrix);
      const len = a.distanceTo(b);
      jr.rod.visible = len > size * 1e-4;
      jr.rod.scale.set(size * 0.006, Math.max(len, 1e-6), size * 0.006);
      alongSegment(jr.rod, a, b);
      jr.ball.position.copy(b);
      const ax = v3(j.axis).applyQuaternion(P.quaternion);
      jr.axis.position.copy(a);
      jr.axis.quaternion.setFromUnitVectors(yAxis, ax.normalize());
    }
    updateClosest(i, f);
    time = t;
    dirty = true;
  }
  function updateClosest(i, f) {
    let best = null;
    for (const c of D.clearances) {
      const a = c.values[i], b = c.values[Math.min(i + 1, N - 1)];
      if (a === null || b === null) continue;
      const v = a + (b - a) * f;
      if (!best || v < best.v) best = { c, v };
    }
    closest.visible = !!best;
    closestText = "";
    if (!best) return;
    const A = byName[best.c.a], B = byName[best.c.b];
    let nb = null;
    for (const sa of A.shapes)
      for (const sb of B.shapes) {
        const n = nearest(worldShape(sa, A.group.matrix), worldShape(sb, B.group.matrix));
        if (!nb || n[2] < nb[2]) nb = n;
      }
    if (!nb) return;
    const pos = closestLine.geometry.getAttribute("position");
    pos.setXYZ(0, nb[0].x, nb[0].y, nb[0].z);
    pos.setXYZ(1, nb[1].x, nb[1].y, nb[1].z);
    pos.needsUpdate = true;
    closestLine.geometry.computeBoundingSphere();
    closestText = `${best.c.a}–${best.c.b} ${(best.v * lf).toFixed(2)} ${lu}`;
    if (closestLabel) { scene.remove(closestLabel); closestLabel.material.map.dispose(); }
    closestLabel = textSprite(closestText, "#aa00aa");
    setLabelSize(closestLabel, 0.8);
    closestLabel.name = "label:closest_approach";
    const mid = nb[0].clone().add(nb[1]).multiplyScalar(0.5).applyMatrix4(world.matrix);
    closestLabel.position.copy(mid);
    closestLabel.visible = labelsOn;
    scene.add(closestLabel);
  }

  // ---- controls bar
  const slider = document.getElementById("slider");
  const timeEl = document.getElementById("time");
  const info = document.getElementById("info");
  const evEl = document.getElementById("events");
  const playBtn = document.getElementById("play");
  let playing = false;
  let speed = 1;
  let trailsOn = true;
  let labelsOn = true;
  let plumesOn = true;
  const evSpans = D.events.map((e) => {
    const s = document.createElement("span");
    s.textContent = `${e.name} ${e.t.toFixed(3)} s`;
    s.style.cursor = "pointer";
    s.onclick = () => { setPlaying(false); setTime(e.t); };
    evEl.appendChild(s);
    return s;
  });
  if (!D.events.length) evEl.textContent = "no events in this run";
  function showTime() {
    slider.value = String(Math.round(((time - t0) / Math.max(t1 - t0, 1e-12)) * 10000));
    timeEl.textContent = `t = ${time.toFixed(3)} s`;
    D.events.forEach((e, n) => evSpans[n].classList.toggle("past", e.t <= time));
    info.textContent = `${D.scenario} — ${D.version} · ${D.frame}, lengths in ${lu}` +
      (closestText ? ` · closest approach ${closestText}` : "");
  }
  function setTime(t) {
    apply(Math.min(Math.max(t, t0), t1));
    showTime();
  }
  function setPlaying(p) {
    playing = p;
    playBtn.textContent = p ? "⏸ pause" : "▶ play";
  }
  slider.addEventListener("input", () => { setPlaying(false); setTime(t0 + (Number(slider.value) / 10000) * (t1 - t0)); });
  playBtn.onclick = () => { if (!playing && time >= t1) setTime(t0); setPlaying(!playing); };
  document.getElementById("speed").onchange = (e) => { speed = Number(e.target.value); };
  document.getElementById("next").onclick = () => {
    const e = D.events.find((x) => x.t > time + 1e-9);
    setPlaying(false);
    setTime(e ? e.t : t1);
  };
  document.getElementById("prev").onclick = () => {
    const e = [...D.events].reverse().find((x) => x.t < time - 1e-9);
    setPlaying(false);
    setTime(e ? e.t : t0);
  };
  for (const btn of document.querySelectorAll("[data-preset]")) btn.onclick = () => { presetCamera(btn.dataset.preset); apply(time); };
  document.getElementById("trails").onchange = (e) => { trailsOn = e.target.checked; apply(time); };
  document.getElementById("labels").onchange = (e) => { labelsOn = e.target.checked; apply(time); };
  document.getElementById("plumes").onchange = (e) => { plumesOn = e.target.checked; apply(time); };
  if (D.runs) {
    const sel = document.createElement("select");
    D.runs.forEach((r, i) => { const o = document.createElement("option"); o.value = i; o.textContent = r.label; sel.appendChild(o); });
    sel.value = String(D.selected_run || 0);
    const highlight = () => spaghetti.forEach((g, i) => g.children.forEach((l) => {
      l.material.opacity = i === Number(sel.value) ? 1 : 0.3;
    }));
    sel.onchange = () => { highlight(); dirty = true; };
    highlight();
    const el = document.getElementById("runs");
    el.append(" runs (trails): ", sel);
  }
  controls.addEventListener("change", () => { dirty = true; });

  // ---- the address: #t=2.5, #t=end, #event=NAME
  function fromHash() {
    const h = decodeURIComponent(location.hash.replace(/^#/, ""));
    const m = /^(t|event|view)=(.*)$/.exec(h);
    if (!m) return false;
    if (m[1] === "t") setTime(m[2] === "end" ? t1 : Number(m[2]) || t0);
    else if (m[1] === "view") { presetCamera(m[2]); apply(time); showTime(); }
    else {
      const e = D.events.find((x) => x.name === m[2]);
      if (e) setTime(e.t);
      else console.warn(`replay: no event '${m[2]}' (events: ${D.events.map((x) => x.name).join(", ")})`);
    }
    return true;
  }
  window.addEventListener("hashchange", () => { setPlaying(false); fromHash(); });

  // ---- loop
  let last = null;
  function loop(now) {
    if (playing) {
      if (last !== null) {
        const t = time + ((now - last) / 1000) * speed;
        setTime(t);
        if (t >= t1) setPlaying(false);
      }
      last = now;
    } else last = null;
    if (dirty) {
      renderer.render(scene, camera);
      frame += 1;
      dirty = false;
    }
    requestAnimationFrame(loop);
  }

  window.addEventListener("resize", resize);
  resize();
  presetCamera("side");
  setTime(t0);
  fromHash();

  // ---- state for tests and the console
  window.sepsimReplay = {
    ready: true,
    get time() { return time; },
    get frame() { return frame; },
    t0, t1,
    events: D.events,
    setTime: (t) => { setPlaying(false); setTime(t); },
    preset: (name) => { presetCamera(name); apply(time); showTime(); },
    // What the scene graph holds now: one group per body with its mesh count, which plumes
    // and joint glyphs are visible (read from the objects themselves).
    state() {
      // runs: the overlaid trails of a sweep's runs or a Monte Carlo study's samples, each
      // with its line count and whether it is drawn highlighted (opaque).
      const out = { time, mode, bodies: [], plumes: {}, joints: {}, closest: closestText, runs: [] };
      for (const g of spaghetti)
        out.runs.push({ label: g.userData.label, lines: g.children.length, visible: g.visible && relRoot.visible,
          highlighted: g.children.length > 0 && g.children.every((l) => l.material.opacity === 1) });
      world.traverse((o) => {
        if (o.userData && o.userData.kind === "body")
          out.bodies.push({ name: o.userData.body, meshes: o.children.filter((c) => c.isMesh && !c.name).length });
        if (o.userData && o.userData.kind === "joint") out.joints[o.userData.joint] = o.visible;
        if (o.userData && o.userData.kind === "plume") out.plumes[o.name.slice(6)] = o.visible && o.parent.visible;
      });
      return out;
    },
    // Screen position [px from the canvas's top left] of a point given in a body's axes.
    project(body, p = [0, 0, 0]) {
      const r = byName[body];
      scene.updateMatrixWorld(true);
      const v = v3(p).applyMatrix4(r.group.matrixWorld).project(camera);
      const w = renderer.domElement.clientWidth, h = renderer.domElement.clientHeight;
      return [((v.x + 1) / 2) * w, ((1 - v.y) / 2) * h];
    },
    // The body drawn at a screen position [px], or null (the first outline hit).
    pick(x, y) {
      const w = renderer.domElement.clientWidth, h = renderer.domElement.clientHeight;
      const ray = new THREE.Raycaster();
      ray.setFromCamera(new THREE.Vector2((x / w) * 2 - 1, 1 - (y / h) * 2), camera);
      scene.updateMatrixWorld(true);
      const hit = ray.intersectObjects(bodies.map((r) => r.group), true)
        .find((o) => o.object.isMesh && !o.object.name && o.object.visible);
      return hit ? hit.object.parent.userData.body : null;
    },
    thrust(body) { return byName[body].data.thrust[lastAtOrBefore(time)]; },
    // A body's pose in the core's axes as the scene graph holds it now: [CG position [m],
    // quaternion [w, x, y, z] of R_core,body] (for comparing with the report's stills).
    relativePose(body) {
      scene.updateMatrixWorld(true);
      const m = core.group.matrixWorld.clone().invert().multiply(byName[body].group.matrixWorld);
      const p = new THREE.Vector3(), q = new THREE.Quaternion(), s = new THREE.Vector3();
      m.decompose(p, q, s);
      return [[p.x, p.y, p.z], [q.w, q.x, q.y, q.z]];
    },
    canvas() { const r = renderer.domElement.getBoundingClientRect(); return [r.left, r.top, r.width, r.height]; },
  };
  requestAnimationFrame(loop);
}
