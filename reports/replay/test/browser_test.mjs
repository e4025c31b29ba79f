// Browser test of the 3-D replay pages (replay.html written by `sepsim report`), in Debian's
// chromium, headless, driven over the DevTools protocol (the `ws` package; no browser
// download). For each report folder given:
//   * the page loads from file:// with no console error, no uncaught exception and no
//     request other than file:// (nor data:/blob:);
//   * the scene holds one group per body, with one mesh per outline primitive;
//   * at every sample time and just before and after every event, each plume is visible
//     exactly when its body's thrust (from the data) is > 0, and each joint glyph exactly
//     while the joint holds — before its `JOINT.released` event and not from it on;
//   * screenshots (core-relative side view) at t = 0 and at the end differ around a point
//     of a body that moved and agree around a point of the core (which does not move in
//     that view);
//   * going to each release event by the page's address (#event=JOINT.released) hides
//     that joint's glyph on the next frame; #t=end and #t=SECONDS open at those instants;
//   * with the flag coast, the run has a plume both shown and hidden (its thrust ends);
//   * with the flag clock, the end-view preset shows each child body of a joint at its clock
//     position (the joint's roll) around the core, in its own colour;
//   * with the flags runsN and selK (a sweep's or a Monte Carlo study's replay): the page holds
//     N overlaid trail groups (read back from its scene), exactly one highlighted, the one
//     labelled run/sample K, whose trails are the replayed run's own core-relative positions;
//     and with the flag light only these, the load, errors and network checks are made (and
//     with --shots one screenshot of the trails at the end).
// Usage: node browser_test.mjs [--chromium PATH] [--shots DIR] REPORTDIR[:NAME[:FLAG,...]]...
// Exit status 0 all passed, 1 a check failed, 77 no chromium (skipped, with the reason).
import { spawn } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import zlib from "node:zlib";
import WebSocket from "ws";

const args = process.argv.slice(2);
let chromium = process.env.SEPSIM_CHROMIUM || "/usr/bin/chromium";
let shots = null;
const pages = [];
for (let i = 0; i < args.length; i += 1) {
  if (args[i] === "--chromium") chromium = args[++i];
  else if (args[i] === "--shots") shots = args[++i];
  else pages.push(args[i]);
}
if (!fs.existsSync(chromium)) {
  console.log(`SKIPPED: no chromium at ${chromium} (apt-get install chromium; scripts/setup.sh does)`);
  process.exit(77);
}

let failures = 0;
let passes = 0;
const t00 = Date.now();
function mark(what) { if (process.env.SEPSIM_REPLAY_TEST_VERBOSE) console.log(`  ${((Date.now() - t00) / 1000).toFixed(1)} s: ${what}`); }
function check(ok, what) {
  if (ok) passes += 1;
  else {
    failures += 1;
    console.log(`FAIL: ${what}`);
  }
  return ok;
}

// ---- a minimal DevTools-protocol client
const profile = fs.mkdtempSync(path.join(os.tmpdir(), "sepsim_replay_chromium_"));
const browser = spawn(chromium, ["--headless=new", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
  "--use-angle=swiftshader", "--no-first-run", "--no-default-browser-check", "--disable-extensions",
  "--disable-background-networking", "--disable-component-update", "--disable-sync", "--hide-scrollbars",
  "--window-size=720,520", "--remote-debugging-port=0", `--user-data-dir=${profile}`, "about:blank"],
{ stdio: ["ignore", "ignore", "pipe"] });
const launched = Date.now();
const endpoint = await new Promise((resolve, reject) => {
  let err = "";
  const timer = setTimeout(() => reject(new Error("chromium did not start in 30 s:\n" + err)), 30000);
  browser.stderr.on("data", (d) => {
    err += d;
    const m = /DevTools listening on (ws:\/\/\S+)/.exec(err);
    if (m) { clearTimeout(timer); resolve(m[1]); }
  });
  browser.on("exit", (c) => reject(new Error(`chromium exited (${c}):\n${err}`)));
});
if (process.env.SEPSIM_REPLAY_TEST_VERBOSE) console.log(`chromium up in ${Date.now() - launched} ms`);
const ws = new WebSocket(endpoint, { perMessageDeflate: false });
await new Promise((r, j) => { ws.once("open", r); ws.once("error", j); });
let nextId = 1;
const pending = new Map();
const listeners = [];
ws.on("message", (msg) => {
  const m = JSON.parse(msg);
  if (m.id && pending.has(m.id)) {
    const { resolve, reject } = pending.get(m.id);
    pending.delete(m.id);
    if (m.error) reject(new Error(JSON.stringify(m.error)));
    else resolve(m.result);
  } else if (m.method) for (const l of listeners) l(m);
});
function send(method, params = {}, sessionId = undefined) {
  const id = nextId++;
  ws.send(JSON.stringify({ id, method, params, sessionId }));
  return new Promise((resolve, reject) => pending.set(id, { resolve, reject }));
}
// CPU seconds (user + system) used so far by chromium and its helper processes (Linux /proc).
function chromiumCpuSeconds() {
  const stat = {};
  for (const d of fs.readdirSync("/proc")) {
    if (!/^\d+$/.test(d)) continue;
    try {
      const f = fs.readFileSync(`/proc/${d}/stat`, "utf8").split(") ")[1].split(" ");
      stat[d] = { ppid: f[1], cpu: Number(f[11]) + Number(f[12]) + Number(f[13]) + Number(f[14]) };
    } catch { /* gone */ }
  }
  const tree = new Set([String(browser.pid)]);
  for (let grew = true; grew;) {
    grew = false;
    for (const [p, v] of Object.entries(stat)) if (!tree.has(p) && tree.has(v.ppid)) { tree.add(p); grew = true; }
  }
  let ticks = 0;
  for (const p of tree) ticks += stat[p] ? stat[p].cpu : 0;
  return ticks / 100; // USER_HZ
}

async function cleanup() {
  try { console.log(`chromium: ${chromiumCpuSeconds().toFixed(1)} s of CPU`); } catch { /* no /proc */ }
  // Browser.close lets chromium end its own processes; SIGKILL only if it has not in 10 s.
  const gone = new Promise((r) => { if (browser.exitCode !== null) r(); else browser.once("exit", r); });
  if (ws.readyState === WebSocket.OPEN) send("Browser.close").catch(() => {});
  const timer = setTimeout(() => { try { browser.kill("SIGKILL"); } catch { /* gone */ } }, 10000);
  await gone;
  clearTimeout(timer);
  ws.close();
  fs.rmSync(profile, { recursive: true, force: true, maxRetries: 5 });
}

// ---- PNG (8-bit RGB/RGBA, not interlaced: what chromium writes) to RGBA pixels
function decodePng(buf) {
  let p = 8, w = 0, h = 0, type = 0;
  const idat = [];
  while (p < buf.length) {
    const len = buf.readUInt32BE(p);
    const kind = buf.toString("ascii", p + 4, p + 8);
    const body = buf.subarray(p + 8, p + 8 + len);
    if (kind === "IHDR") {
      w = body.readUInt32BE(0); h = body.readUInt32BE(4); type = body[9];
      if (body[8] !== 8 || body[12] !== 0 || (type !== 2 && type !== 6)) throw new Error("unsupported PNG");
    } else if (kind === "IDAT") idat.push(body);
    p += 12 + len;
  }
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const bpp = type === 6 ? 4 : 3, stride = w * bpp;
  const out = Buffer.alloc(w * h * 4);
  let prev = Buffer.alloc(stride);
  for (let y = 0; y < h; y += 1) {
    const f = raw[y * (stride + 1)];
    const line = Buffer.from(raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1)));
    for (let x = 0; x < stride; x += 1) {
      const a = x >= bpp ? line[x - bpp] : 0, b = prev[x], c = x >= bpp ? prev[x - bpp] : 0;
      let v = 0;
      if (f === 1) v = a; else if (f === 2) v = b; else if (f === 3) v = (a + b) >> 1;
      else if (f === 4) { const pp = a + b - c, pa = Math.abs(pp - a), pb = Math.abs(pp - b), pc = Math.abs(pp - c); v = pa <= pb && pa <= pc ? a : pb <= pc ? b : c; }
      line[x] = (line[x] + v) & 255;
    }
    for (let x = 0; x < w; x += 1) {
      out[(y * w + x) * 4] = line[x * bpp]; out[(y * w + x) * 4 + 1] = line[x * bpp + 1];
      out[(y * w + x) * 4 + 2] = line[x * bpp + 2]; out[(y * w + x) * 4 + 3] = bpp === 4 ? line[x * bpp + 3] : 255;
    }
    prev = line;
  }
  return { w, h, data: out };
}
// Fraction of pixels in the square of half-width r around (cx, cy) whose colour differs by
// more than 24 (of 255) in some channel: antialiasing and the sprite edges stay below that.
function changed(a, b, cx, cy, r) {
  let n = 0, d = 0;
  for (let y = Math.round(cy - r); y <= Math.round(cy + r); y += 1)
    for (let x = Math.round(cx - r); x <= Math.round(cx + r); x += 1) {
      if (x < 0 || y < 0 || x >= a.w || y >= a.h) continue;
      const i = (y * a.w + x) * 4;
      n += 1;
      if (Math.max(Math.abs(a.data[i] - b.data[i]), Math.abs(a.data[i + 1] - b.data[i + 1]), Math.abs(a.data[i + 2] - b.data[i + 2])) > 24) d += 1;
    }
  return n ? d / n : NaN;
}
function hueSat(r, g, b) {
  const mx = Math.max(r, g, b), mn = Math.min(r, g, b), c = mx - mn;
  if (c === 0) return [0, 0];
  let h = mx === r ? ((g - b) / c) % 6 : mx === g ? (b - r) / c + 2 : (r - g) / c + 4;
  return [(h * 60 + 360) % 360, c / mx];
}

// ---- one page
async function testPage(dir, name, flags) {
  const clock = flags.includes("clock"), expectNoThrust = flags.includes("coast"), light = flags.includes("light");
  const runsWanted = Number((flags.find((f) => /^runs\d+$/.test(f)) || "runs-1").slice(4));
  const selWanted = (flags.find((f) => /^sel\d+$/.test(f)) || "").slice(3);
  const file = path.resolve(dir, "replay.html");
  if (!check(fs.existsSync(file), `${name}: ${file} exists`)) return;
  const url = "file://" + file;
  const { targetId } = await send("Target.createTarget", { url: "about:blank" });
  const { sessionId } = await send("Target.attachToTarget", { targetId, flatten: true });
  const S = (m, p) => send(m, p, sessionId);
  const errors = [], requests = [];
  const onEvent = (m) => {
    if (m.sessionId !== sessionId) return;
    if (m.method === "Runtime.consoleAPICalled" && (m.params.type === "error" || m.params.type === "assert"))
      errors.push("console." + m.params.type + ": " + m.params.args.map((a) => a.value ?? a.description).join(" "));
    if (m.method === "Runtime.exceptionThrown") errors.push("exception: " + JSON.stringify(m.params.exceptionDetails.exception?.description || m.params.exceptionDetails.text));
    if (m.method === "Log.entryAdded" && m.params.entry.level === "error") errors.push("log: " + m.params.entry.text);
    if (m.method === "Network.requestWillBeSent") requests.push(m.params.request.url);
  };
  listeners.push(onEvent);
  await S("Runtime.enable"); await S("Log.enable"); await S("Network.enable"); await S("Page.enable");
  await S("Emulation.setDeviceMetricsOverride", { width: 720, height: 520, deviceScaleFactor: 1, mobile: false });
  await S("Page.navigate", { url: url + "#t=0" });
  const ev = async (expression) => {
    const r = await S("Runtime.evaluate", { expression, awaitPromise: true, returnByValue: true });
    if (r.exceptionDetails) throw new Error(`${expression}: ${JSON.stringify(r.exceptionDetails)}`);
    return r.result.value;
  };
  const deadline = Date.now() + 30000;
  while (!(await ev("!!(window.sepsimReplay && (sepsimReplay.ready || sepsimReplay.error))").catch(() => false))) {
    if (Date.now() > deadline) break;
    await new Promise((r) => setTimeout(r, 100));
  }
  const ready = await ev("!!(window.sepsimReplay && sepsimReplay.ready)").catch(() => false);
  if (!check(ready, `${name}: the page is ready (${await ev("window.sepsimReplay && sepsimReplay.error").catch(() => "")})`)) return;
  mark(`${name}: ready`);
  const nextFrame = "new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))";
  await ev(nextFrame);
  const D = await ev("window.SEPSIM_REPLAY_DATA");
  const T = D.t;
  const lastAtOrBefore = (t) => { let s = 0; while (s + 1 < T.length && T[s + 1] <= t) s += 1; return s; };

  // Bodies: one group each, a mesh per outline primitive.
  const st0 = await ev("sepsimReplay.state()");
  check(st0.bodies.length === D.bodies.length && new Set(st0.bodies.map((b) => b.name)).size === D.bodies.length,
    `${name}: one group per body (${st0.bodies.map((b) => b.name)} vs ${D.bodies.length})`);
  for (const b of D.bodies) {
    const g = st0.bodies.find((x) => x.name === b.name);
    check(g && g.meshes === b.outline.length, `${name}: ${b.name} has ${b.outline.length} outline meshes (${g && g.meshes})`);
  }

  // The overlaid trails of the runs or samples, one highlighted: the replayed one.
  if (runsWanted >= 0) {
    const runs = st0.runs || [];
    const lit = runs.map((r, i) => (r.highlighted ? i : -1)).filter((i) => i >= 0);
    check(runs.length === runsWanted && (D.runs || []).length === runsWanted,
      `${name}: the page holds ${runsWanted} overlaid trail groups (${runs.length} in the scene, ${(D.runs || []).length} in the data)`);
    check(runs.every((r) => r.lines === D.bodies.length - 1 && r.visible),
      `${name}: each group has a visible trail per body other than the core (${runs.map((r) => r.lines)})`);
    check(lit.length === 1 && lit[0] === D.selected_run,
      `${name}: exactly one group highlighted, the selected one (${lit} vs ${D.selected_run})`);
    if (lit.length === 1) {
      const label = runs[lit[0]].label;
      if (selWanted) check(new RegExp(`\\b${selWanted}\\b`).test(label), `${name}: the highlighted group is ${selWanted} ('${label}')`);
      // Its trails are the replayed run's own core-relative positions: first and last points
      // (both thinned from the same history; 4 decimals in the data → 2e-4 m).
      for (const b of D.bodies) {
        if (b.name === D.core) continue;
        const tr = D.runs[lit[0]].trails[b.name], rel = b.relative;
        const n = tr.length, m = rel.length;
        const d0 = Math.max(...[0, 1, 2].map((c) => Math.abs(tr[c] - rel[c])));
        const d1 = Math.max(...[0, 1, 2].map((c) => Math.abs(tr[n - 3 + c] - rel[m - 3 + c])));
        check(d0 < 2e-4 && d1 < 2e-4, `${name}: the highlighted trail of ${b.name} is the replayed run's (${d0}, ${d1} m)`);
      }
    }
    // Another selection in the page's run list moves the highlight.
    const other = (D.selected_run + 1) % Math.max(1, runsWanted);
    const lit2 = await ev(`(() => { const s = document.querySelector('#runs select'); s.value = '${other}'; s.onchange();
      return sepsimReplay.state().runs.map((r, i) => r.highlighted ? i : -1).filter(i => i >= 0); })()`);
    check(lit2.length === 1 && lit2[0] === other, `${name}: choosing group ${other} in the list highlights it alone (${lit2})`);
  }
  if (light) {
    if (shots) { // the trails at the end, core-relative side view, names and plumes off
      await ev("document.getElementById('labels').click(); document.getElementById('plumes').click(); sepsimReplay.preset('side'); sepsimReplay.setTime(sepsimReplay.t1)");
      await ev(nextFrame);
      const [x, y] = await ev("sepsimReplay.canvas()");
      const r = await S("Page.captureScreenshot", { format: "png", clip: { x, y, width: 720, height: 520 - 84, scale: 1 } });
      fs.mkdirSync(shots, { recursive: true });
      fs.writeFileSync(path.join(shots, `replay_${name}_trails_end.png`), Buffer.from(r.data, "base64"));
      await ev("document.getElementById('labels').click(); document.getElementById('plumes').click()");
    }
    await ev(nextFrame);
    const foreign = requests.filter((u) => !/^(file|data|blob|about):/.test(u));
    check(foreign.length === 0, `${name}: no network request (${foreign.slice(0, 3)})`);
    check(errors.length === 0, `${name}: no console error (${errors.slice(0, 3).join(" | ")})`);
    listeners.splice(listeners.indexOf(onEvent), 1);
    await send("Target.closeTarget", { targetId });
    return;
  }

  // Plumes while thrusting, joint glyphs while held, at the samples and around the events.
  const times = new Set(T.filter((_, i) => i % Math.max(1, Math.floor(T.length / 40)) === 0));
  for (const e of D.events) for (const dt of [-1e-3, 0, 1e-3]) times.add(Math.min(Math.max(e.t + dt, T[0]), T[T.length - 1]));
  times.add(T[T.length - 1]);
  let plumeOn = 0, plumeOff = 0, wrongPlume = 0, wrongJoint = 0;
  const released = Object.fromEntries(D.events.filter((e) => e.name.endsWith(".released")).map((e) => [e.name.slice(0, -9), e.t]));
  for (const t of [...times].sort((a, b) => a - b)) {
    const st = await ev(`sepsimReplay.setTime(${t}), sepsimReplay.state()`);
    const s = lastAtOrBefore(t);
    for (const b of D.bodies)
      for (const p of b.plumes) {
        const want = b.thrust[s] > 0, got = st.plumes[`${b.name}.${p.name}`];
        if (got !== want) { wrongPlume += 1; if (wrongPlume < 4) console.log(`  plume ${b.name}.${p.name} at t=${t}: shown ${got}, thrust ${b.thrust[s]}`); }
        want ? (plumeOn += 1) : (plumeOff += 1);
      }
    for (const j of D.joints) {
      const want = j.name in released ? t < released[j.name] : j.types[0] !== "free";
      if (st.joints[j.name] !== want) { wrongJoint += 1; if (wrongJoint < 4) console.log(`  joint ${j.name} at t=${t}: shown ${st.joints[j.name]}, held ${want}`); }
    }
  }
  check(wrongPlume === 0, `${name}: plumes shown exactly while thrust > 0 (${wrongPlume} wrong of ${plumeOn + plumeOff})`);
  if (expectNoThrust) check(plumeOn > 0 && plumeOff > 0, `${name}: the plume is both shown and hidden in this run (${plumeOn} on, ${plumeOff} off)`);
  check(wrongJoint === 0, `${name}: joint glyphs shown exactly while held (${wrongJoint} wrong over ${times.size} times)`);
  check(Object.keys(released).length > 0, `${name}: the run has release events`);

  mark(`${name}: states checked`);
  // The report's stills (stills.json: the instants and poses they are drawn with) agree with
  // the page's scene graph at the same instants: both compose the same world poses of the
  // scene data, so they agree up to the rounding of stills.json (6 decimals in m, 7 in the
  // quaternion). Drawn from the history's own channels instead, they would differ by the
  // scene data's rounding (4 decimals in m: ~1e-4 m), which the 1e-5 m limit catches.
  const stillsFile = path.resolve(dir, "stills.json");
  if (check(fs.existsSync(stillsFile), `${name}: the report wrote stills.json`)) {
    const stills = JSON.parse(fs.readFileSync(stillsFile, "utf8"));
    let worstD = 0, worstA = 0;
    for (const [n, t] of stills.t_s.entries()) {
      await ev(`sepsimReplay.setTime(${t})`);
      for (const [b, v] of Object.entries(stills.bodies)) {
        const [d, q] = await ev(`sepsimReplay.relativePose(${JSON.stringify(b)})`);
        const qs = v.quaternion[n];
        // Angle of qs⁻¹ q: 2 atan2(|vector part|, |w|) (acos of the dot product is
        // ill-conditioned near 1).
        const w = qs[0] * q[0] + qs[1] * q[1] + qs[2] * q[2] + qs[3] * q[3];
        const x = qs[0] * q[1] - q[0] * qs[1] - (qs[2] * q[3] - qs[3] * q[2]);
        const y = qs[0] * q[2] - q[0] * qs[2] - (qs[3] * q[1] - qs[1] * q[3]);
        const z = qs[0] * q[3] - q[0] * qs[3] - (qs[1] * q[2] - qs[2] * q[1]);
        worstD = Math.max(worstD, Math.hypot(d[0] - v.d_m[n][0], d[1] - v.d_m[n][1], d[2] - v.d_m[n][2]));
        worstA = Math.max(worstA, 2 * Math.atan2(Math.hypot(x, y, z), Math.abs(w)));
      }
    }
    console.log(`  ${name}: stills vs replay: ${worstD.toExponential(2)} m, ${worstA.toExponential(2)} rad`);
    check(stills.t_s.length > 2 && worstD < 1e-5 && worstA < 1e-5,
      `${name}: ${stills.t_s.length} stills and the replay at the same instants agree (worst ${worstD.toExponential(2)} m, ${worstA.toExponential(2)} rad)`);
  }
  // Screenshots of the side view at t = 0 and at the end.
  const [cx0, cy0] = await ev("sepsimReplay.canvas()");
  const shot = async (file) => {
    await ev(nextFrame);
    const r = await S("Page.captureScreenshot", { format: "png", clip: { x: cx0, y: cy0, width: 720, height: 520 - 84, scale: 1 } });
    const png = Buffer.from(r.data, "base64");
    if (shots) { fs.mkdirSync(shots, { recursive: true }); fs.writeFileSync(path.join(shots, file), png); }
    return decodePng(png);
  };
  await ev("document.getElementById('labels').click()"); // names off: they move with the bodies
  await ev("sepsimReplay.preset('side'); sepsimReplay.setTime(sepsimReplay.t0)");
  const a = await shot(`replay_${name}_side_t0.png`);
  // A point of the core seen at both times (not behind another body), and the nose of a
  // joint's child that is seen at the end and moved.
  const P = (body, pt) => ev(`sepsimReplay.project(${JSON.stringify(body)}, ${JSON.stringify(pt)})`);
  const pick = (xy) => ev(`sepsimReplay.pick(${xy[0]}, ${xy[1]})`);
  // Points on the core's first primitive's axis, shifted across it in z (the side view
  // looks along y): candidates whose pixel and its neighbours show the core.
  const axisPoints = (body) => {
    const o = body.outline[0];
    if (!o || o.type !== "capsule" && o.type !== "frustum") return [[0, 0, 0]];
    const r = o.radius ?? Math.min(o.radius_from, o.radius_to);
    const out = [];
    for (let dz = -0.9; dz <= 0.91; dz += 0.05)
      for (let i = 0; i <= 8; i += 1) out.push(o.from.map((v, c) => v + ((o.to[c] - v) * i) / 8 + (c === 2 ? dz * r : 0)));
    return out;
  };
  const seenAround = async (xy, body, r) => {
    for (const [dx, dy] of [[0, 0], [-r, -r], [r, -r], [-r, r], [r, r]])
      if ((await pick([xy[0] + dx, xy[1] + dy])) !== body) return false;
    return true;
  };
  const coreBody = D.bodies.find((x) => x.name === D.core);
  const children = D.joints.map((j) => D.bodies.find((x) => x.name === j.child)).filter((x) => x && x.name !== D.core);
  const seen0 = [];
  for (const q of axisPoints(coreBody)) { const xy = await P(D.core, q); if (await seenAround(xy, D.core, 2)) seen0.push([q, xy]); }
  const tips0 = [];
  for (const c of children) tips0.push(await P(c.name, c.outline[0].from || c.outline[0].center || [0, 0, 0]));
  await ev("sepsimReplay.setTime(sepsimReplay.t1)");
  const b = await shot(`replay_${name}_side_end.png`);
  let still = null, moved = null;
  for (const [q, xy0] of seen0) {
    const xy1 = await P(D.core, q);
    check(Math.hypot(xy1[0] - xy0[0], xy1[1] - xy0[1]) < 0.5, `${name}: the core stays put in the core-relative view`);
    if (await seenAround(xy1, D.core, 2)) { still = [q, xy1]; break; }
  }
  for (const [n, c] of children.entries()) {
    const xy1 = await P(c.name, c.outline[0].from || c.outline[0].center || [0, 0, 0]);
    if ((await seenAround(xy1, c.name, 3)) && Math.hypot(xy1[0] - tips0[n][0], xy1[1] - tips0[n][1]) > 20) { moved = [c.name, xy1]; break; }
  }
  if (!check(still && moved, `${name}: a point of the core seen at both times (${!!still}) and a moved, seen nose (${!!moved})`)) return;
  const same = changed(a, b, still[1][0], still[1][1], 2);
  const diff = changed(a, b, moved[1][0], moved[1][1], 3);
  check(same < 0.05, `${name}: pixels around the core at ${still[0]} (body axes) agree at t = 0 and at the end (${(100 * same).toFixed(1)} % changed)`);
  check(diff > 0.5, `${name}: pixels around ${moved[0]}'s nose at the end differ from t = 0 (${(100 * diff).toFixed(1)} % changed)`);

  mark(`${name}: screenshots compared`);
  // Scrubbing to each release (by the address): the glyph is gone on the next frame.
  for (const [j, t] of Object.entries(released)) {
    const before = await ev(`sepsimReplay.setTime(${t - 0.01}), ${nextFrame}.then(() => sepsimReplay.state().joints[${JSON.stringify(j)}])`);
    const f0 = await ev("sepsimReplay.frame");
    const after = await ev(`location.hash = ${JSON.stringify("#event=" + j + ".released")}, ${nextFrame}.then(() => [sepsimReplay.state().joints[${JSON.stringify(j)}], sepsimReplay.time, sepsimReplay.frame])`);
    check(before === true && after[0] === false && Math.abs(after[1] - t) < 1e-9 && after[2] > f0,
      `${name}: #event=${j}.released hides ${j}'s glyph on the next frame (before ${before}, after ${after})`);
  }

  // The address names an instant: #t=end and #t=SECONDS.
  const tMid = Number(((T[0] + T[T.length - 1]) / 2).toFixed(3));
  const atEnd = await ev(`location.hash = "#t=end", ${nextFrame}.then(() => sepsimReplay.time)`);
  const atMid = await ev(`location.hash = "#t=${tMid}", ${nextFrame}.then(() => sepsimReplay.time)`);
  check(atEnd === T[T.length - 1] && Math.abs(atMid - tMid) < 1e-12,
    `${name}: #t=end opens at the end (${atEnd} vs ${T[T.length - 1]}) and #t=${tMid} at ${atMid}`);

  mark(`${name}: scrubbed`);
  // The end view: each joint's child at its clock position (roll from 12 o'clock, seen from
  // aft: clockwise), in its colour.
  if (clock) {
    // Plumes off: seen from aft the camera looks through the core's plume.
    await ev("document.getElementById('plumes').click(); sepsimReplay.preset('end'); sepsimReplay.setTime(sepsimReplay.t0)");
    const img = await shot(`replay_${name}_end_t0.png`);
    await ev("document.getElementById('plumes').click()");
    const c = await ev(`sepsimReplay.project(${JSON.stringify(D.core)})`);
    for (const j of D.joints) {
      if (j.parent !== D.core) continue;
      const p = await ev(`sepsimReplay.project(${JSON.stringify(j.child)})`);
      const ang = ((Math.atan2(p[0] - c[0], c[1] - p[1]) * 180) / Math.PI + 360) % 360;
      let dAng = Math.abs(ang - ((j.roll_deg % 360) + 360) % 360);
      dAng = Math.min(dAng, 360 - dAng);
      // 3°: the CG is off the hinge line by the cg's butt-line/waterline offsets (a few
      // tenths of a degree here); the projection is exact.
      check(dAng < 3, `${name}: ${j.child} at ${ang.toFixed(1)}° clockwise from 12 o'clock in the end view, roll ${j.roll_deg}°`);
      const i = (Math.round(p[1]) * img.w + Math.round(p[0])) * 4;
      const [hp, sp] = hueSat(img.data[i], img.data[i + 1], img.data[i + 2]);
      const col = D.bodies.find((x) => x.name === j.child).color;
      const [hb] = hueSat(parseInt(col.slice(1, 3), 16), parseInt(col.slice(3, 5), 16), parseInt(col.slice(5, 7), 16));
      const dh = Math.min(Math.abs(hp - hb), 360 - Math.abs(hp - hb));
      check(sp > 0.3 && dh < 20, `${name}: the pixel at ${j.child}'s CG has its colour (hue ${hp.toFixed(0)} vs ${hb.toFixed(0)}, saturation ${sp.toFixed(2)})`);
    }
  }
  await ev("document.getElementById('labels').click()");
  if (shots) {
    await ev("sepsimReplay.preset('inertial'); sepsimReplay.setTime((sepsimReplay.t0 + sepsimReplay.t1) / 2)");
    await shot(`replay_${name}_inertial_mid.png`);
  }
  await ev(nextFrame);
  const foreign = requests.filter((u) => !/^(file|data|blob|about):/.test(u));
  check(foreign.length === 0, `${name}: no network request (${foreign.slice(0, 3)})`);
  check(errors.length === 0, `${name}: no console error (${errors.slice(0, 3).join(" | ")})`);
  listeners.splice(listeners.indexOf(onEvent), 1);
  await send("Target.closeTarget", { targetId });
}

const started = Date.now();
try {
  for (const p of pages) {
    const [dir, name, flags = ""] = p.split(":");
    await testPage(dir, name || path.basename(path.dirname(path.resolve(dir))), flags.split(","));
  }
} catch (e) {
  check(false, `the browser test stopped: ${e.stack || e}`);
} finally {
  await cleanup();
}
console.log(`replay browser test: ${((Date.now() - started) / 1000).toFixed(1)} s in chromium`);
console.log(`${passes} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);
