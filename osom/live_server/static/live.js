// osom live: the page. Draws the scene the server sends once (osom's own meshes), moves it
// with the poses of every frame, fills the panels, and sends the operator's levers.
// Frames: NED (x north, y east, z down); the scene's root turns it to three.js's z-up view.
"use strict";

// frames: received; applied: drawn (only the latest of those received since the last
// animation frame); renders: WebGL draws (one per animation frame with something new)
const osom = window.osom = {connected: false, hello: null, hellos: 0, frames: 0, firstAt: null, lastAt: null,
                            last: null, applied: 0, renders: 0, errors: [], acks: [], estop: false, ended: false, sent: 0};

// -- the lever mapping (shown on the page) ------------------------------------------------
// value: +1 or -1 of the lever's full scale while the key is held; 0 when released
const KEYS = [
  ["slew", +1, ["ArrowRight", "KeyD"], "slew towards starboard (q1 +)"],
  ["slew", -1, ["ArrowLeft", "KeyA"], "slew towards port (q1 -)"],
  ["boom", +1, ["ArrowUp", "KeyW"], "boom cylinder out (luff up)"],
  ["boom", -1, ["ArrowDown", "KeyS"], "boom cylinder in (luff down)"],
  ["jib", +1, ["KeyI"], "jib cylinder out"],
  ["jib", -1, ["KeyK"], "jib cylinder in"],
  ["winch", +1, ["KeyQ"], "winch pays out"],
  ["winch", -1, ["KeyE"], "winch hauls in"],
];
const ACTION_KEYS = {"Space": ["estop", "e-stop on / off"], "KeyP": ["pause", "pause / resume"], "KeyN": ["step", "one frame (paused)"]};
// gamepad (the browser's standard mapping): axis -> lever (sign: stick up or right is +)
const PAD_AXES = [[0, "slew", +1, "left stick x"], [1, "boom", -1, "left stick y"],
                  [3, "jib", -1, "right stick y"], [2, "winch", +1, "right stick x"]];
const PAD_BUTTONS = {0: ["estop", "button 0 (A / cross): e-stop on / off"], 9: ["pause", "button 9 (start): pause / resume"]};
const DEADZONE = 0.12;

let ws = null, scene, camera, renderer, controls, root, bodies = {}, wire = null, carpet = null;
// the drawing: a frame that arrives is only kept (pending); the next animation frame applies
// the latest one and renders, so a page that draws slower than frames arrive skips to the
// newest pose instead of working through a backlog, and nothing is drawn when nothing changed
// (software WebGL on a busy machine holds the page up while it draws, frames' delivery too)
let pending = null, redraw = true;
let levers = {}, leverValue = {}, keyHeld = {}, padValue = {}, paused = false;

function send(obj) {
  if (ws && ws.readyState === WebSocket.OPEN) { ws.send(JSON.stringify(obj)); osom.sent++; }
}

// -- three.js ------------------------------------------------------------------------------
function initView() {
  const view = document.getElementById("view");
  renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(1);
  renderer.setSize(view.clientWidth, view.clientHeight);
  renderer.setClearColor(0x9db8d0);
  view.appendChild(renderer.domElement);
  scene = new THREE.Scene();
  camera = new THREE.PerspectiveCamera(45, view.clientWidth / view.clientHeight, 0.5, 3000);
  camera.up.set(0, 0, 1);
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.set(-50, 80, 120);
  scene.add(sun);
  root = new THREE.Group();          // NED -> (x north, y west, z up): 180 degrees about x
  root.rotation.x = Math.PI;
  scene.add(root);
  controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.addEventListener("change", () => { redraw = true; });
  window.addEventListener("resize", () => {
    camera.aspect = view.clientWidth / view.clientHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(view.clientWidth, view.clientHeight);
    redraw = true;
  });
  (function loop() {
    requestAnimationFrame(loop);
    pollGamepad();
    if (pending !== null && bodies.order) { applyFrame(pending); pending = null; osom.applied++; redraw = true; }
    if (redraw) { redraw = false; renderer.render(scene, camera); osom.renders++; }
  })();
}

function meshOf(nodes, faces, colour, opts) {
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.Float32BufferAttribute(nodes, 3));
  g.setIndex(faces);
  g.computeVertexNormals();
  const m = new THREE.MeshLambertMaterial(Object.assign({color: new THREE.Color(colour[0], colour[1], colour[2]),
                                                         side: THREE.DoubleSide}, opts || {}));
  return new THREE.Mesh(g, m);
}

function buildScene(h) {
  while (root.children.length) root.remove(root.children[0]);
  bodies = {};
  for (const b of h.bodies) {
    const m = meshOf(b.nodes, b.faces, b.colour);
    m.matrixAutoUpdate = false;
    bodies[b.name] = m;
    root.add(m);
  }
  bodies.order = h.bodies.map(b => b.name);
  carpet = meshOf(h.carpet.nodes, h.carpet.faces, [0.15, 0.35, 0.62], {transparent: true, opacity: 0.75});
  root.add(carpet);
  wire = null;
  if (h.wire) {
    const g = new THREE.BufferGeometry();
    // h.wire points: the tip, a segmented wire's nodes, the payload (the export's wire)
    g.setAttribute("position", new THREE.Float32BufferAttribute(new Array(3 * h.wire).fill(0), 3));
    wire = new THREE.Line(g, new THREE.LineBasicMaterial({color: 0x111111}));
    wire.frustumCulled = false;
    root.add(wire);
  }
  osom.view = null;                  // the camera is placed at the first frame
  pending = null;
  redraw = true;
}

function placeCamera(f) {
  // looking at the crane column from astern, to port and above (z up)
  const i = bodies.order.indexOf("vessel.column");
  const p = f.poses[i >= 0 ? i : 0];
  const target = new THREE.Vector3(p[9], -p[10], -p[11]);
  camera.position.set(target.x - 70, target.y + 50, target.z + 38);
  controls.target.copy(target);
  controls.update();
  osom.view = target;
}

function applyFrame(f) {
  bodies.order.forEach((name, i) => {
    const p = f.poses[i];
    bodies[name].matrix.set(p[0], p[1], p[2], p[9], p[3], p[4], p[5], p[10], p[6], p[7], p[8], p[11], 0, 0, 0, 1);
    bodies[name].matrixWorldNeedsUpdate = true;
  });
  if (!osom.view) placeCamera(f);
  if (wire && f.wire) {
    const a = wire.geometry.attributes.position;
    for (let k = 0; k < f.wire.length && k < a.array.length; k++) a.array[k] = f.wire[k];
    a.needsUpdate = true;
  }
  if (carpet && f.eta) {
    const a = carpet.geometry.attributes.position;
    for (let k = 0; k < f.eta.length; k++) a.array[3 * k + 2] = -f.eta[k];   // down = -elevation
    a.needsUpdate = true;
    carpet.geometry.computeVertexNormals();
  }
  fillPanels(f);
  const st = document.getElementById("status");
  const rate = osom.frames > 1 ? (osom.frames - 1) / ((osom.lastAt - osom.firstAt) / 1000) : 0;
  st.textContent = `${osom.hello.case}  t = ${f.t.toFixed(2)} s  lag ${(1000 * f.lag).toFixed(0)} ms  ` +
                   `${rate.toFixed(1)} frames/s` + (osom.estop ? "  E-STOP" : "") + (paused ? "  paused" : "") +
                   (osom.ended ? "  ended" : "") + seaText(f.sea);
}

// -- panels ----------------------------------------------------------------------------------
const SHOW = {"Pa": ["bar a", 1e-5], "rad": ["deg", 180 / Math.PI], "N": ["kN", 1e-3], "m": ["m", 1], "m/s": ["m/s", 1]};
function shown(v, unit) {
  const [u, k] = SHOW[unit] || [unit, 1];
  return [v === null ? "-" : (v * k).toFixed(Math.abs(v * k) >= 100 ? 1 : 3), u];
}

function buildPanels(h) {
  const box = document.getElementById("panels");
  box.innerHTML = "";
  for (const p of h.panels) {
    if (!p.items.length && !p.criteria.length) continue;
    const t = document.createElement("table");
    let html = `<tr><td colspan=3><h2>${p.name}</h2></td></tr>`;
    for (const it of p.items)
      html += `<tr><td>${it.label}</td><td class=v id="s:${it.signal}">-</td><td>${it.unit}</td></tr>`;
    for (const i of p.criteria) {
      const c = h.criteria[i];
      const [lim, u] = shown(c.limit, c.unit);
      html += `<tr class=crit title="${c.describe} (${c.source}); shown: its value at this frame, not over the window"><td>${c.name} (${c.stat})</td>` +
              `<td class=v id="c:${i}">-</td><td>${c.sense === "max" ? "&le;" : "&ge;"} ${lim} ${u}</td></tr>`;
    }
    t.innerHTML = html;
    box.appendChild(t);
  }
  const lv = document.getElementById("levers");
  lv.innerHTML = Object.entries(h.levers).map(([k, v]) =>
    `<tr><td>${k}</td><td class=v id="l:${k}">0</td><td>of &plusmn;${v.full} (${v.unit})</td></tr>`).join("");
  const keys = document.getElementById("keys");
  keys.innerHTML = KEYS.map(([l, s, ks, what]) => `<tr><td>${ks.map(k => `<kbd>${k.replace("Key", "")}</kbd>`).join(" ")}</td><td>${what}</td></tr>`).join("") +
    Object.entries(ACTION_KEYS).map(([k, [, what]]) => `<tr><td><kbd>${k.replace("Key", "")}</kbd></td><td>${what}</td></tr>`).join("") +
    PAD_AXES.map(([a, l, s, what]) => `<tr><td>pad ${what}</td><td>${l} lever${s < 0 ? " (up is +)" : ""}</td></tr>`).join("") +
    Object.values(PAD_BUTTONS).map(([, what]) => `<tr><td>pad</td><td>${what}</td></tr>`).join("");
}

function fillPanels(f) {
  const h = osom.hello;
  for (const p of h.panels)
    for (const it of p.items) {
      const e = document.getElementById("s:" + it.signal), v = f.sig[it.signal];
      if (e) e.textContent = v === null || v === undefined ? "-" : (v * it.factor).toFixed(Math.abs(v * it.factor) >= 100 ? 1 : 3);
    }
  h.criteria.forEach((c, i) => {
    const e = document.getElementById("c:" + i), v = f.crit[i];
    if (!e) return;
    e.textContent = shown(v, c.unit)[0];
    const ok = v === null ? true : (c.sense === "max" ? v <= c.limit : v >= c.limit);
    e.className = "v " + (ok ? "ok" : "bad");
  });
}

// -- levers ---------------------------------------------------------------------------------------
function setLever(name, value) {
  const full = levers[name].full;
  value = Math.max(-full, Math.min(full, value));
  if (leverValue[name] === value) return;
  leverValue[name] = value;
  send({cmd: "lever", name: name, value: value});
  const e = document.getElementById("l:" + name);
  if (e) e.textContent = value.toFixed(3);
}

function keyLevers() {
  const v = {};
  for (const [name, sign, codes] of KEYS)
    if (codes.some(c => keyHeld[c])) v[name] = (v[name] || 0) + sign;
  for (const name of Object.keys(levers)) {
    const k = v[name] || 0, p = padValue[name] || 0;
    setLever(name, (p !== 0 ? p : Math.sign(k)) * levers[name].full);   // the gamepad before the keys
  }
}

function action(what) {
  // the e-stop and pause shown are the run's (the server's state messages and frames), not
  // this page's guess: another page, a notebook or a replay's refusal may have changed them
  if (what === "estop") send({cmd: "estop", on: !osom.estop});
  else if (what === "pause") send({cmd: paused ? "resume" : "pause"});
  else if (what === "step") send({cmd: "step"});
}
function seaText(sea) {                // the sea state as last asked (Live.sea_state)
  if (!sea) return "";
  const deg = sea.heading === null ? "" : `, towards ${(sea.heading * 180 / Math.PI).toFixed(0)} deg`;
  if (sea.hs === null) return `  sea${deg}`;
  return sea.hs === 0 ? "  calm" : `  Hs ${sea.hs.toFixed(2)} m, Tp ${sea.tp.toFixed(1)} s${deg}`;
}
function markEstop() { document.getElementById("estop").classList.toggle("on", osom.estop); }
function runState(m) {                 // a state message or a frame: the run's e-stop and pause
  // a frame encoded before the latest state message (seq not above the state's) may arrive
  // after it: its older state is not to override the newer one
  if (m.type === "state") osom.stateSeq = m.seq || 0;
  else if (m.seq <= (osom.stateSeq || 0)) return;
  if (typeof m.estop === "boolean") osom.estop = m.estop;
  if (typeof m.paused === "boolean") paused = m.paused;
  markEstop();
}

window.addEventListener("keydown", e => {
  if (e.target && e.target.tagName === "INPUT") return;        // typing a set-point moves nothing
  if (ACTION_KEYS[e.code]) { if (!e.repeat) action(ACTION_KEYS[e.code][0]); e.preventDefault(); return; }
  if (KEYS.some(k => k[2].includes(e.code))) { keyHeld[e.code] = true; keyLevers(); e.preventDefault(); }
});
window.addEventListener("keyup", e => { if (keyHeld[e.code]) { delete keyHeld[e.code]; keyLevers(); } });
window.addEventListener("blur", () => { keyHeld = {}; if (osom.hello) keyLevers(); });

let padButtons = {};
function pollGamepad() {
  if (!osom.hello || !navigator.getGamepads) return;
  const pad = Array.from(navigator.getGamepads()).find(p => p);
  const info = document.getElementById("gamepad");
  if (!pad) { info.textContent = "gamepad: none connected"; return; }
  info.textContent = "gamepad: " + pad.id;
  let changed = false;
  for (const [axis, name, sign] of PAD_AXES) {
    let a = pad.axes[axis] || 0;
    a = Math.abs(a) < DEADZONE ? 0 : sign * (a - Math.sign(a) * DEADZONE) / (1 - DEADZONE);
    a = Math.round(a * 50) / 50;     // 2 % steps: no message for noise
    if (padValue[name] !== a) { padValue[name] = a; changed = true; }
  }
  if (changed) keyLevers();
  for (const [b, [what]] of Object.entries(PAD_BUTTONS)) {
    const down = !!(pad.buttons[b] && pad.buttons[b].pressed);
    if (down && !padButtons[b]) action(what);
    padButtons[b] = down;
  }
}

// -- the connection -----------------------------------------------------------------------------
function connect() {
  const url = (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws";
  ws = new WebSocket(url);
  ws.onopen = () => { osom.connected = true; };
  ws.onclose = () => {
    osom.connected = false;
    if (osom.ended) return;          // the run is over: nothing to reconnect to
    document.getElementById("status").textContent = "disconnected: reconnecting...";
    setTimeout(connect, 1000);
  };
  ws.onmessage = ev => {
    const m = JSON.parse(ev.data);
    if (m.type === "hello") {
      osom.hello = m;
      osom.hellos++;
      levers = m.levers;
      leverValue = {};
      buildScene(m);
      buildPanels(m);
    } else if (m.type === "frame") {
      const now = performance.now();
      if (osom.firstAt === null) osom.firstAt = now;
      osom.lastAt = now;
      osom.frames++;
      osom.last = m;
      runState(m);
      pending = m;                   // drawn at the next animation frame (the latest only)
    } else if (m.type === "state") {
      runState(m);
    } else if (m.type === "ended") {
      osom.ended = true;
      document.getElementById("status").textContent =
        `${osom.hello ? osom.hello.case : "the run"} ended` + (m.t === null ? "" : ` at t = ${m.t.toFixed(2)} s`);
    } else if (m.type === "error") {
      osom.errors.push(m.error);
      document.getElementById("errors").textContent = m.error;
    } else if (m.type === "ack") {
      osom.acks.push(m.cmd);
      if (osom.acks.length > 200) osom.acks.splice(0, 100);
    }
  };
}

// the sea state (waves travelling towards the heading) and the DP set-point: blank fields
// are left as they are; headings typed in degrees, sent in radians (Live.set_sea, set_dp)
function fields(cmd, names) {
  const m = {cmd: cmd};
  for (const [id, key, deg] of names) {
    const v = document.getElementById(id).value.trim();
    if (v !== "") m[key] = deg ? Number(v) * Math.PI / 180 : Number(v);
  }
  if (Object.keys(m).length > 1) send(m);
}
document.getElementById("sea_apply").onclick = () => fields("sea", [["sea_hs", "hs"], ["sea_tp", "tp"],
                                                                  ["sea_heading", "heading", true], ["sea_ramp", "ramp"]]);
document.getElementById("dp_apply").onclick = () => fields("dp", [["dp_north", "north"], ["dp_east", "east"],
                                                                ["dp_heading", "heading", true]]);
document.getElementById("pause").onclick = () => send({cmd: "pause"});
document.getElementById("resume").onclick = () => send({cmd: "resume"});
document.getElementById("step").onclick = () => send({cmd: "step"});
document.getElementById("estop").onclick = () => action("estop");
initView();
connect();
