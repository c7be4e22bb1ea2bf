// The viewer of `auvlab view` (core/app/include/auvlab/app/episode_view.h): builds the scene from the
// inlined episode data (format "auvlab-episode-view/1", docs/view.md) and replays it over time.
// three.js r111 globals (THREE, THREE.OrbitControls); world frame ENU, z up.
'use strict';

const data = JSON.parse(document.getElementById('episode-data').textContent);
const HULL_SCALE = 6;     // the hull is ~1.3 m in a workspace of hundreds of metres
const TARGET_MARK_M = 2;  // drawn radius of a target
const BACKGROUND = 0x0b1e2d;

function meshGeometry(mesh) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(mesh.vertices, 3));
  g.setIndex(mesh.triangles);
  g.computeVertexNormals();
  return g;
}

function lineGeometry(points) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(points.flat(), 3));
  return g;
}

function setPose(object, pose) {
  object.position.set(pose[0], pose[1], pose[2]);
  object.quaternion.set(pose[4], pose[5], pose[6], pose[3]);  // data: w, x, y, z
}

// Seabed coloured by depth: deep blue in the trenches to sand on the ridges.
function seabedMesh(seabed) {
  const g = meshGeometry(seabed);
  const z = seabed.vertices.filter((_, i) => i % 3 === 2);
  const lo = Math.min(...z), hi = Math.max(...z);
  const deep = new THREE.Color(0x1d3b58), high = new THREE.Color(0xc2b280), c = new THREE.Color();
  const colours = [];
  for (const v of z) {
    c.copy(deep).lerp(high, hi > lo ? (v - lo) / (hi - lo) : 0.5);
    colours.push(c.r, c.g, c.b);
  }
  g.setAttribute('color', new THREE.Float32BufferAttribute(colours, 3));
  const vertexColors = THREE.VertexColors !== undefined ? THREE.VertexColors : true;
  return new THREE.Mesh(g, new THREE.MeshLambertMaterial({vertexColors, side: THREE.DoubleSide}));
}

function workspaceBox(ws) {
  const size = [0, 1, 2].map((k) => ws.max[k] - ws.min[k]);
  const box = new THREE.LineSegments(
      new THREE.EdgesGeometry(new THREE.BoxBufferGeometry(...size)),
      new THREE.LineBasicMaterial({color: 0x4f6d7a}));
  box.position.set(...[0, 1, 2].map((k) => 0.5 * (ws.max[k] + ws.min[k])));
  return box;
}

// The hull along body x (a capsule or box), scaled for visibility, with a nose cone showing heading.
function vehicleObject(hull) {
  const group = new THREE.Group();
  const material = new THREE.MeshLambertMaterial({color: 0xffd23f});
  const length = hull.type === 'box' ? hull.size_m[0] : hull.length_m;
  const radius = hull.type === 'box' ? 0.5 * Math.max(hull.size_m[1], hull.size_m[2]) : hull.radius_m;
  const body = new THREE.Mesh(new THREE.CylinderBufferGeometry(radius, radius, length, 16), material);
  body.rotation.z = -Math.PI / 2;  // cylinder axis y -> body x
  const nose = new THREE.Mesh(new THREE.ConeBufferGeometry(radius, 2 * radius, 16), material);
  nose.rotation.z = -Math.PI / 2;
  nose.position.x = 0.5 * length + radius;
  group.add(body, nose);
  group.scale.setScalar(HULL_SCALE);
  return group;
}

function currentArrows(current) {
  const group = new THREE.Group();
  const speeds = current.velocity.map((v) => Math.hypot(...v));
  const top = Math.max(1e-9, ...speeds);
  current.points.forEach((p, i) => {
    const v = new THREE.Vector3(...current.velocity[i]);
    if (speeds[i] < 1e-6) return;
    const length = 15 * speeds[i] / top;
    group.add(new THREE.ArrowHelper(v.normalize(), new THREE.Vector3(...p), length, 0x5bc0eb, 3, 1.5));
  });
  return group;
}

const canvasWidth = () => window.innerWidth, canvasHeight = () => window.innerHeight;
const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
renderer.setPixelRatio(1);
renderer.setSize(canvasWidth(), canvasHeight());
document.body.insertBefore(renderer.domElement, document.body.firstChild);

const scene = new THREE.Scene();
scene.background = new THREE.Color(BACKGROUND);
scene.add(new THREE.AmbientLight(0xffffff, 0.55));
const sun = new THREE.DirectionalLight(0xffffff, 0.7);
sun.position.set(0.3, -0.5, 1);
scene.add(sun);

const ws = data.workspace;
const centre = new THREE.Vector3(...[0, 1, 2].map((k) => 0.5 * (ws.max[k] + ws.min[k])));
const extent = Math.max(...[0, 1, 2].map((k) => ws.max[k] - ws.min[k]));
const camera = new THREE.PerspectiveCamera(45, canvasWidth() / canvasHeight(), 0.5, 20 * extent);
camera.up.set(0, 0, 1);
camera.position.set(centre.x - 0.9 * extent, centre.y - 1.1 * extent, centre.z + 0.8 * extent);
const controls = new THREE.OrbitControls(camera, renderer.domElement);
controls.target.copy(centre);
controls.update();

scene.add(workspaceBox(ws));
if (data.seabed) scene.add(seabedMesh(data.seabed));

const obstacleMaterial = new THREE.MeshLambertMaterial({color: 0x8a8f98});
const movingObstacles = [];
for (const o of data.obstacles) {
  const mesh = new THREE.Mesh(meshGeometry(o), obstacleMaterial);
  setPose(mesh, o.poses[0]);
  scene.add(mesh);
  if (o.moving) {
    movingObstacles.push({mesh, poses: o.poses});
    scene.add(new THREE.Line(
        lineGeometry(o.poses.map((p) => p.slice(0, 3))),
        new THREE.LineDashedMaterial({color: 0x8a8f98, dashSize: 2, gapSize: 2})));
  }
}

const frames = data.frames;
const lastFrame = frames.time_s.length - 1;
const vehiclePath = frames.vehicle.map((v) => v.slice(0, 3));
scene.add(new THREE.Line(
    lineGeometry(vehiclePath),
    new THREE.LineBasicMaterial({color: 0xffd23f, transparent: true, opacity: 0.25})));
const travelled = new THREE.Line(lineGeometry(vehiclePath), new THREE.LineBasicMaterial({color: 0xffd23f}));
scene.add(travelled);
const vehicle = vehicleObject(data.hull);
scene.add(vehicle);

const targetCount = frames.targets[0].length;
const targetMarks = [];
for (let i = 0; i < targetCount; ++i) {
  const path = frames.targets.map((f) => f[i].slice(0, 3));
  scene.add(new THREE.Line(
      lineGeometry(path), new THREE.LineBasicMaterial({color: 0xff5a5f, transparent: true, opacity: 0.35})));
  const mark = new THREE.Mesh(
      new THREE.SphereBufferGeometry(TARGET_MARK_M, 16, 12),
      new THREE.MeshLambertMaterial({color: 0xff5a5f}));
  scene.add(mark);
  targetMarks.push(mark);
}

// Events: a green ring where each target was captured, a red cross where a collision ended the episode.
for (const e of data.events) {
  const p = frames.vehicle[e.frame];
  if (e.type === 'capture') {
    const ring = new THREE.Mesh(
        new THREE.TorusBufferGeometry(data.capture_radius_m, 0.4, 8, 32),
        new THREE.MeshBasicMaterial({color: 0x3ddc84}));
    ring.position.set(p[0], p[1], p[2]);
    scene.add(ring);
  } else if (e.type === 'collision' || e.type === 'out_of_bounds') {
    const cross = new THREE.Group();
    for (const axis of [[1, 1, 0], [1, -1, 0], [0, 0, 1]]) {
      const d = new THREE.Vector3(...axis).normalize().multiplyScalar(4);
      cross.add(new THREE.Line(
          lineGeometry([[-d.x, -d.y, -d.z], [d.x, d.y, d.z]]),
          new THREE.LineBasicMaterial({color: 0xff2020})));
    }
    cross.position.set(p[0], p[1], p[2]);
    scene.add(cross);
  }
}

const arrows = currentArrows(data.current);
scene.add(arrows);

const slider = document.getElementById('time');
slider.max = String(lastFrame);
const clock = document.getElementById('clock');
const r = data.result;
document.getElementById('title').textContent =
    `${data.scene} / ${data.agent}${data.supervisor && data.supervisor !== 'off' ? ' + supervisor' : ''}` +
    ` / episode ${data.episode}: ${r.termination}, ${r.targets_captured} captured, path ` +
    `${r.path_length_m.toFixed(0)} m`;

function showFrame(k) {
  const v = frames.vehicle[k];
  vehicle.position.set(v[0], v[1], v[2]);
  vehicle.rotation.set(0, 0, 0);
  vehicle.rotateZ(v[3]);   // yaw about world z
  vehicle.rotateY(-v[4]);  // pitch, nose up positive
  frames.targets[k].forEach((t, i) => {
    targetMarks[i].position.set(t[0], t[1], t[2]);
    targetMarks[i].material.color.set(t[3] ? 0x3ddc84 : 0xff5a5f);
  });
  for (const o of movingObstacles) setPose(o.mesh, o.poses[k]);
  travelled.geometry.setDrawRange(0, k + 1);
  arrows.visible = document.getElementById('show-current').checked;
  clock.textContent = `t = ${frames.time_s[k].toFixed(1)} s  clearance ${frames.clearance_m[k].toFixed(1)} m`;
  renderer.render(scene, camera);
}

let playing = false, lastTick = 0;
document.getElementById('play').addEventListener('click', (e) => {
  playing = !playing;
  e.target.textContent = playing ? 'pause' : 'play';
  if (playing && Number(slider.value) >= lastFrame) slider.value = '0';
});
slider.addEventListener('input', () => showFrame(Number(slider.value)));
document.getElementById('show-current').addEventListener('change', () => showFrame(Number(slider.value)));
controls.addEventListener('change', () => showFrame(Number(slider.value)));
window.addEventListener('resize', () => {
  camera.aspect = canvasWidth() / canvasHeight();
  camera.updateProjectionMatrix();
  renderer.setSize(canvasWidth(), canvasHeight());
  showFrame(Number(slider.value));
});

const stepSeconds = lastFrame > 0 ? frames.time_s[1] - frames.time_s[0] : 0.5;
function tick(now) {
  if (playing && now - lastTick > 1000 * stepSeconds / Number(document.getElementById('speed').value)) {
    lastTick = now;
    const k = Math.min(lastFrame, Number(slider.value) + 1);
    slider.value = String(k);
    showFrame(k);
    if (k === lastFrame) document.getElementById('play').click();
  }
  requestAnimationFrame(tick);
}
// #frame=K opens the page at frame K (a link to a moment of the episode).
const linked = /frame=(\d+)/.exec(location.hash);
slider.value = String(linked ? Math.min(lastFrame, Number(linked[1])) : 0);
showFrame(Number(slider.value));
requestAnimationFrame(tick);

// #selftest (the page's test, tests/scripts/test_view.sh): is the canvas drawn, and does moving the slider
// move the vehicle on screen? The answer goes into <pre id="selftest"> for `chromium --dump-dom`.
function canvasStatistics() {
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
  const pixels = new Uint8Array(4 * w * h);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  const bg = new THREE.Color(BACKGROUND);
  const bgRgb = [bg.r, bg.g, bg.b].map((c) => Math.round(255 * c));
  let drawn = 0;
  const colours = new Set();
  for (let i = 0; i < pixels.length; i += 4) {
    if (Math.abs(pixels[i] - bgRgb[0]) + Math.abs(pixels[i + 1] - bgRgb[1]) +
            Math.abs(pixels[i + 2] - bgRgb[2]) >
        12)
      ++drawn;
    colours.add((pixels[i] >> 3) << 10 | (pixels[i + 1] >> 3) << 5 | pixels[i + 2] >> 3);
  }
  return {pixels, drawn_fraction: drawn / (w * h), colours: colours.size};
}

function vehicleOnScreen() {
  const p = vehicle.position.clone().project(camera);
  return [(p.x + 1) / 2 * canvasWidth(), (1 - p.y) / 2 * canvasHeight()];
}

if (location.hash === '#selftest') {
  slider.value = '0';
  showFrame(0);
  const first = canvasStatistics();
  const before = vehicleOnScreen();
  slider.value = String(lastFrame);
  slider.dispatchEvent(new Event('input'));
  const last = canvasStatistics();
  const after = vehicleOnScreen();
  let changed = 0;
  for (let i = 0; i < first.pixels.length; i += 4)
    if (first.pixels[i] !== last.pixels[i] || first.pixels[i + 1] !== last.pixels[i + 1] ||
        first.pixels[i + 2] !== last.pixels[i + 2])
      ++changed;
  document.getElementById('selftest').textContent = JSON.stringify({
    frames: lastFrame + 1,
    obstacles: data.obstacles.length,
    drawn_fraction: first.drawn_fraction,
    colours: first.colours,
    vehicle_px_first: before,
    vehicle_px_last: after,
    vehicle_moved_px: Math.hypot(after[0] - before[0], after[1] - before[1]),
    changed_pixels: changed,
    errors: window.auvlabErrors,
  });
}
