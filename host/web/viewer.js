// thermomap's live page: a client of the Foxglove WebSocket protocol (foxglove.websocket.v1) that
// draws the map as points with three.js. The server's channels: /map (foxglove.PointCloud,
// 24-byte points: x y z temperature hot_probability float32, red green blue uint8), /anomalies
// (foxglove.SceneUpdate), /trajectory (foxglove.PosesInFrame), /tf (foxglove.FrameTransform),
// /fused_image (foxglove.CompressedImage), /stats (thermomap.Stats).
"use strict";

const token = new URLSearchParams(location.search).get("token");
const wsUrl = `ws://${location.host}/` + (token ? `?token=${encodeURIComponent(token)}` : "");
const state = { voxels: 0, anomalies: [], connected: false, stats: null };
window.thermomap = state;

// --- the scene ---------------------------------------------------------------------------
const view = document.getElementById("view");
const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.setClearColor(0x202020);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(50, 1, 0.1, 5000);
camera.up.set(0, 0, 1);
camera.position.set(30, -30, 25);
const controls = new THREE.OrbitControls(camera, renderer.domElement);

// Points grow in place: positions, the source fields, and the colours of the current mode.
let capacity = 0, count = 0;
let position = new Float32Array(0), temperature = new Float32Array(0), hot = new Float32Array(0);
let rgb = new Uint8Array(0), colour = new Float32Array(0), label = new Int8Array(0);
const keyOf = new Map();  // 2 cm cell of a voxel's centroid -> its index (an update replaces it)
let keyAt = [];           // index -> its key
// While the camera moves at most this many points are drawn: the points are kept in a random
// order (each new one swapped with a random earlier one), so the first N are a uniform sample.
// ?budget=N sets it; 25,000 keeps software GL (SwiftShader, 2 cores) at about 30 frames/s.
const movingBudget = Number(new URLSearchParams(location.search).get("budget") || 25000);
const geometry = new THREE.BufferGeometry();
const material = new THREE.PointsMaterial({ size: 3, sizeAttenuation: false, vertexColors: THREE.VertexColors });
const cloud = new THREE.Points(geometry, material);
scene.add(cloud);
const boxes = new THREE.Group();
scene.add(boxes);
let path = null, rig = null;

function grow(need) {
  if (need <= capacity) return;
  const n = Math.max(need, capacity * 2, 65536);
  const extend = (a, k) => { const b = new a.constructor(n * k); b.set(a); return b; };
  position = extend(position, 3); temperature = extend(temperature, 1); hot = extend(hot, 1);
  rgb = extend(rgb, 3); colour = extend(colour, 3); label = extend(label, 1);
  capacity = n;
  geometry.setAttribute("position", new THREE.BufferAttribute(position, 3));
  geometry.setAttribute("color", new THREE.BufferAttribute(colour, 3));
}

// --- colours -----------------------------------------------------------------------------
const inferno = [[0, 0, 4], [66, 10, 104], [147, 38, 103], [221, 81, 58], [252, 165, 10], [252, 255, 164]];
function infernoAt(t, out, o) {
  t = Math.min(1, Math.max(0, t)) * (inferno.length - 1);
  const i = Math.min(inferno.length - 2, Math.floor(t)), f = t - i;
  for (let k = 0; k < 3; ++k) out[o + k] = (inferno[i][k] * (1 - f) + inferno[i + 1][k] * f) / 255;
}
let range = null;
function autoRange() {
  const t = [];
  for (let i = 0; i < count; i += Math.max(1, Math.floor(count / 20000))) if (isFinite(temperature[i])) t.push(temperature[i]);
  t.sort((a, b) => a - b);
  if (!t.length) return [0, 1];
  return [t[Math.floor(0.02 * (t.length - 1))], t[Math.floor(0.98 * (t.length - 1))]];
}
function mode() { return document.querySelector("input[name=mode]:checked").value; }
function recolour() {
  if (!range) {
    range = autoRange();
    document.getElementById("lo").value = range[0].toFixed(1);
    document.getElementById("hi").value = range[1].toFixed(1);
  }
  const m = mode(), lo = range[0], span = Math.max(0.1, range[1] - range[0]);
  const tmp = [0, 0, 0];
  for (let i = 0; i < count; ++i) {
    const o = 3 * i, t = temperature[i];
    const r = rgb[o] / 255, g = rgb[o + 1] / 255, b = rgb[o + 2] / 255;
    if (m === "rgb") { colour[o] = r; colour[o + 1] = g; colour[o + 2] = b; continue; }
    if (m === "semantic") {
      const l = label[i];
      colour[o] = l > 0 ? 0.9 : l < 0 ? 0.16 : 0.63; colour[o + 1] = l > 0 ? 0.12 : l < 0 ? 0.35 : 0.63; colour[o + 2] = l > 0 ? 0.12 : l < 0 ? 0.92 : 0.63;
      continue;
    }
    if (!isFinite(t)) { colour[o] = colour[o + 1] = colour[o + 2] = 0.35; continue; }
    infernoAt((t - lo) / span, colour, o);
    if (m === "fused") {
      const w = hot[i] >= 0.5 ? 0.7 : 0.3;
      colour[o] = w * colour[o] + (1 - w) * r; colour[o + 1] = w * colour[o + 1] + (1 - w) * g; colour[o + 2] = w * colour[o + 2] + (1 - w) * b;
    }
  }
  geometry.attributes.color.needsUpdate = true;
  dirty = true;
}

// --- messages ----------------------------------------------------------------------------
function bytesOf(b64) {
  const s = atob(b64), out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; ++i) out[i] = s.charCodeAt(i);
  return out;
}
let framed = false;
function onPointCloud(msg) {
  const data = bytesOf(msg.data), stride = msg.point_stride, n = Math.floor(data.length / stride);
  const dv = new DataView(data.buffer);
  grow(count + n);
  for (let k = 0; k < n; ++k) {
    const p = k * stride, x = dv.getFloat32(p, true), y = dv.getFloat32(p + 4, true), z = dv.getFloat32(p + 8, true);
    const key = `${x},${y},${z}`;
    let i = keyOf.get(key);
    if (i === undefined) {
      i = count++;
      const j = Math.floor(Math.random() * count);  // i's place goes to a random earlier point, which moves to i
      if (j !== i) { moveTo(j, i); }
      i = j;
      keyOf.set(key, i);
      keyAt[i] = key;
    }
    position[3 * i] = x; position[3 * i + 1] = y; position[3 * i + 2] = z;
    temperature[i] = dv.getFloat32(p + 12, true); hot[i] = dv.getFloat32(p + 16, true);
    rgb[3 * i] = data[p + 20]; rgb[3 * i + 1] = data[p + 21]; rgb[3 * i + 2] = data[p + 22];
  }
  state.voxels = count;
  geometry.attributes.position.needsUpdate = true;
  geometry.computeBoundingSphere();
  labelPoints();
  recolour();
  if (!framed && count > 0) { frameAll(); framed = true; }
  showFigures();
}
function moveTo(from, to) {
  for (let k = 0; k < 3; ++k) { position[3 * to + k] = position[3 * from + k]; rgb[3 * to + k] = rgb[3 * from + k]; }
  temperature[to] = temperature[from]; hot[to] = hot[from]; label[to] = label[from];
  keyAt[to] = keyAt[from];
  keyOf.set(keyAt[to], to);
}
function labelPoints() {
  label.fill(0, 0, count);
  for (const a of state.anomalies)
    for (let i = 0; i < count; ++i) {
      const x = position[3 * i], y = position[3 * i + 1], z = position[3 * i + 2];
      if (x >= a.min[0] && x <= a.max[0] && y >= a.min[1] && y <= a.max[1] && z >= a.min[2] && z <= a.max[2]) label[i] = a.hot ? 1 : -1;
    }
}
function onSceneUpdate(msg) {
  while (boxes.children.length) boxes.remove(boxes.children[0]);
  state.anomalies = [];
  const list = document.getElementById("anomalies");
  list.innerHTML = "";
  for (const e of msg.entities) {
    const c = e.cubes[0], meta = Object.fromEntries(e.metadata.map((m) => [m.key, m.value]));
    const p = c.pose.position, s = c.size;
    const a = { id: e.id, hot: meta.kind === "hot", centre: [p.x, p.y, p.z], text: e.texts.length ? e.texts[0].text : e.id,
                min: [p.x - s.x / 2, p.y - s.y / 2, p.z - s.z / 2], max: [p.x + s.x / 2, p.y + s.y / 2, p.z + s.z / 2] };
    state.anomalies.push(a);
    const box = new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.BoxGeometry(s.x, s.y, s.z)),
                                       new THREE.LineBasicMaterial({ color: a.hot ? 0xff5040 : 0x4a90ff }));
    box.position.set(p.x, p.y, p.z);
    boxes.add(box);
    const li = document.createElement("li");
    li.className = a.hot ? "hot" : "cold";
    li.textContent = a.text;
    li.onclick = () => flyTo(a);
    list.appendChild(li);
  }
  labelPoints();
  recolour();
  showFigures();
}
function onPoses(msg) {
  if (path) scene.remove(path);
  const pts = msg.poses.map((q) => new THREE.Vector3(q.position.x, q.position.y, q.position.z));
  path = new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), new THREE.LineBasicMaterial({ color: 0x40ff80 }));
  scene.add(path);
}
function onTransform(msg) {
  if (!rig) { rig = new THREE.AxesHelper(1.0); scene.add(rig); }
  rig.position.set(msg.translation.x, msg.translation.y, msg.translation.z);
  rig.quaternion.set(msg.rotation.x, msg.rotation.y, msg.rotation.z, msg.rotation.w);
  if (document.getElementById("follow").checked) {
    const offset = camera.position.clone().sub(controls.target);
    controls.target.copy(rig.position);
    camera.position.copy(rig.position).add(offset);
  }
}
function onImage(msg) {
  const img = document.getElementById("fused");
  img.src = `data:image/${msg.format};base64,${msg.data}`;
  img.style.display = "block";
}
function showFigures() {
  const s = state.stats || {};
  const rows = [["voxels", count], ["anomalies", state.anomalies.length]];
  if (s.frames_per_second != null) rows.push(["frames/s", s.frames_per_second.toFixed(1)]);
  if (s.coverage != null) rows.push(["coverage", (100 * s.coverage).toFixed(1) + " %"]);
  document.getElementById("figures").innerHTML = rows.map(([k, v]) => `${k}: ${v}`).join("<br>");
  document.getElementById("status").textContent =
    `${state.connected ? "connected" : "disconnected"}: ${count} voxels, ${state.anomalies.length} anomalies`;
}

const handlers = { "/map": onPointCloud, "/anomalies": onSceneUpdate, "/trajectory": onPoses, "/tf": onTransform,
                   "/fused_image": onImage, "/stats": (m) => { state.stats = m; showFigures(); } };
const topicOf = new Map();
function connect() {
  const ws = new WebSocket(wsUrl, ["foxglove.websocket.v1"]);
  ws.binaryType = "arraybuffer";
  ws.onopen = () => { state.connected = true; showFigures(); };
  ws.onclose = () => { state.connected = false; showFigures(); };
  ws.onmessage = (ev) => {
    if (typeof ev.data === "string") {
      const m = JSON.parse(ev.data);
      if (m.op !== "advertise") return;
      const subscriptions = m.channels.map((c, k) => { topicOf.set(k + 1, c.topic); return { id: k + 1, channelId: c.id }; });
      ws.send(JSON.stringify({ op: "subscribe", subscriptions }));
      return;
    }
    const dv = new DataView(ev.data);
    if (dv.getUint8(0) !== 1) return;
    const topic = topicOf.get(dv.getUint32(1, true));
    const handler = handlers[topic];
    if (handler) handler(JSON.parse(new TextDecoder().decode(new Uint8Array(ev.data, 13))));
  };
}

// --- camera and interaction --------------------------------------------------------------
// The 5th..95th percentile box of a sample (the first points: a uniform sample), so far sparse
// returns do not shrink the structure to a speck.
function frameAll() {
  const n = Math.min(count, 20000), lo = [], hi = [];
  for (let k = 0; k < 3; ++k) {
    const v = [];
    for (let i = 0; i < n; ++i) v.push(position[3 * i + k]);
    v.sort((a, b) => a - b);
    lo.push(v[Math.floor(0.05 * (n - 1))]);
    hi.push(v[Math.floor(0.95 * (n - 1))]);
  }
  const centre = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2);
  const radius = Math.max(1, 0.5 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));
  controls.target.copy(centre);
  camera.position.copy(centre).add(new THREE.Vector3(1, -1, 0.8).normalize().multiplyScalar(radius / Math.tan(25 * Math.PI / 180)));
  controls.update();
}
function flyTo(a) {
  const c = new THREE.Vector3(...a.centre);
  const size = Math.max(2, ...a.max.map((v, k) => v - a.min[k]));
  const dir = camera.position.clone().sub(controls.target).normalize();
  controls.target.copy(c);
  camera.position.copy(c).add(dir.multiplyScalar(size * 3));
  document.getElementById("follow").checked = false;
}
for (const r of document.querySelectorAll("input[name=mode]")) r.onchange = recolour;
for (const id of ["lo", "hi"])
  document.getElementById(id).onchange = () => {
    range = [parseFloat(document.getElementById("lo").value), parseFloat(document.getElementById("hi").value)];
    recolour();
  };
function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
}
window.addEventListener("resize", resize);
resize();
// Frames are drawn on demand: while the camera moves (or turns by itself) the budget's sample,
// once it rests the whole map.
let moving = false, lastMove = 0, dirty = true, frames = 0, since = performance.now();
controls.addEventListener("change", () => {
  if (!moving) { frames = 0; since = performance.now(); }
  moving = true;
  lastMove = performance.now();
});
document.getElementById("spin").onchange = (e) => { controls.autoRotate = e.target.checked; };
function animate() {
  requestAnimationFrame(animate);
  controls.update();
  if (moving && performance.now() - lastMove > 250) { moving = false; dirty = true; }
  if (!moving && !dirty) return;
  geometry.setDrawRange(0, moving ? Math.min(count, movingBudget) : count);
  renderer.render(scene, camera);
  dirty = false;
  if (!moving) return;
  if (++frames % 30 === 0) { state.fps = (30 * 1000) / (performance.now() - since); since = performance.now(); }
}
grow(1);
animate();
connect();
