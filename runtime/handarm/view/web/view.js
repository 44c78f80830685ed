// handarm-run view: a run's robot in 3-D over time, from the data handarm-run put in the page (a file) or
// serves (live). The frames' poses come from the model's joint tree at each row's joint values, with the
// products of model::forwardKinematics (world = parent · origin · joint motion), so the data is the joint
// values once: no poses per row and frame.
(function () {
  'use strict';

  const dataElement = document.getElementById('handarm-data');
  const input = JSON.parse(dataElement.textContent);
  dataElement.textContent = '';  // the parsed copy is the only one
  const run = input.run;
  const robot = run.robot;
  const frames = robot.frames;
  const nq = robot.joints.length;
  const message = document.getElementById('message');
  // The URL's fragment: read at load (#t=, #play, #size=, #frame=task, #solo=...); what a link can repeat of the
  // controls (the framing, the soloed joint) is written back into it.
  const fragment = new URLSearchParams(location.hash.slice(1));
  function setFragment(name, value) {
    if (value === null) fragment.delete(name); else fragment.set(name, value);
    history.replaceState(null, '', `#${fragment}`);
  }

  // ---- The rows: one typed array per series, `width` numbers a row; grown in place when live.
  const widths = { t: 1, q: nq, q_command: nq, xd: 6, x: 6, force: 3, contact: 1, alpha: 3, error_mm: 1 };
  const exact = { t: true, q: true };  // float64: the kinematics are checked on these
  const series = { rows: 0, capacity: 0, arrays: {}, behaviour: [], phase: [] };

  function decode(text, Type) {
    const binary = atob(text);
    const bytes = new Uint8Array(binary.length);
    for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
    return new Type(bytes.buffer);
  }

  function reserve(rows) {
    if (rows <= series.capacity) return;
    const capacity = Math.max(rows, 2 * series.capacity, 1024);
    for (const name in widths) {
      const Type = exact[name] ? Float64Array : Float32Array;
      const grown = new Type(capacity * widths[name]).fill(NaN);
      if (series.arrays[name]) grown.set(series.arrays[name].subarray(0, series.rows * widths[name]));
      series.arrays[name] = grown;
    }
    series.capacity = capacity;
  }

  // A chunk of rows [from, rows): base64 typed arrays (the page's file) or JSON numbers (live, null: nan).
  function absorb(chunk) {
    const binary = typeof chunk.t === 'string';
    if (binary && chunk.from === 0 && series.rows === 0) {
      for (const name in widths) series.arrays[name] = decode(chunk[name], exact[name] ? Float64Array : Float32Array);
      series.capacity = chunk.rows;
    } else {
      reserve(chunk.rows);
      for (const name in widths) {
        const target = series.arrays[name];
        const offset = chunk.from * widths[name];
        const values = chunk[name];
        for (let i = 0; i < values.length; ++i) target[offset + i] = values[i] === null ? NaN : values[i];
      }
    }
    series.rows = Math.max(series.rows, chunk.rows);
    series.behaviour = chunk.behaviour;
    series.phase = chunk.phase;
  }

  // ---- Kinematics: world poses as 12 numbers, the rotation row by row, then the translation.
  function multiply(a, b, out) {  // out = a · b (out may not be a or b)
    for (let r = 0; r < 3; ++r) {
      for (let c = 0; c < 3; ++c) {
        out[3 * r + c] = a[3 * r] * b[c] + a[3 * r + 1] * b[3 + c] + a[3 * r + 2] * b[6 + c];
      }
      out[9 + r] = a[3 * r] * b[9] + a[3 * r + 1] * b[10] + a[3 * r + 2] * b[11] + a[9 + r];
    }
  }

  const jointMotion = new Float64Array(12);
  const jointFrame = new Float64Array(12);
  function motion(frame, value) {  // the joint's own transform at `value`
    const m = jointMotion;
    m.fill(0);
    m[0] = m[4] = m[8] = 1;
    if (frame.type === 'revolute' || frame.type === 'continuous') {
      const [x, y, z] = frame.axis;
      const s = Math.sin(value), c = Math.cos(value), v = 1 - c;
      m[0] = c + x * x * v; m[1] = x * y * v - z * s; m[2] = x * z * v + y * s;
      m[3] = y * x * v + z * s; m[4] = c + y * y * v; m[5] = y * z * v - x * s;
      m[6] = z * x * v - y * s; m[7] = z * y * v + x * s; m[8] = c + z * z * v;
    } else if (frame.type === 'prismatic') {
      m[9] = frame.axis[0] * value; m[10] = frame.axis[1] * value; m[11] = frame.axis[2] * value;
    }
    return m;
  }

  const newPoses = () => frames.map(() => new Float64Array(12));
  // Poses of every frame at the joint values q[offset .. offset + nq).
  function forwardKinematics(q, offset, poses) {
    for (let i = 0; i < frames.length; ++i) {
      const frame = frames[i];
      if (frame.parent < 0) {
        poses[i].set(frame.origin);
        continue;
      }
      multiply(poses[frame.parent], frame.origin, jointFrame);
      // A mimic joint's value is multiplier · its leader's + offset (1 and 0 for the others).
      if (frame.q >= 0) multiply(jointFrame, motion(frame, frame.multiplier * q[offset + frame.q] + frame.offset), poses[i]);
      else poses[i].set(jointFrame);
    }
  }

  function transformPoint(pose, p) {
    return [pose[0] * p[0] + pose[1] * p[1] + pose[2] * p[2] + pose[9],
            pose[3] * p[0] + pose[4] * p[1] + pose[5] * p[2] + pose[10],
            pose[6] * p[0] + pose[7] * p[1] + pose[8] * p[2] + pose[11]];
  }

  function toMatrix4(pose, matrix) {
    return matrix.set(pose[0], pose[1], pose[2], pose[9], pose[3], pose[4], pose[5], pose[10],
                      pose[6], pose[7], pose[8], pose[11], 0, 0, 0, 1);
  }

  const frameIndex = {};
  frames.forEach((frame, i) => { frameIndex[frame.name] = i; });
  const taskPoints = run.task.points.map((p) => ({ frame: frameIndex[p.frame], point: p.point }));

  // ---- The scene (z up, as the robots' base frames).
  const container = document.getElementById('view');
  const renderer = webGLRenderer();
  if (renderer) {
    renderer.setPixelRatio(1);
    renderer.setClearColor(0xf4f4f2);
    container.appendChild(renderer.domElement);
  } else {
    // The view says so and what to do; the panel (status, plots, time) works without it.
    document.getElementById('no-webgl').hidden = false;
    for (const button of document.querySelectorAll('.needs-webgl')) button.hidden = true;
  }
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
  camera.up.set(0, 0, 1);
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.set(2, -3, 4);
  scene.add(sun);
  const controls = renderer && new THREE.OrbitControls(camera, renderer.domElement);

  // Null where the browser gives no WebGL (turned off, or no driver it trusts).
  function webGLRenderer() {
    // No multisampling: in a browser without a GPU (SwiftShader, the tests' and CI's) it costs 6x the frame
    // (13 against 77 frames/s for the 15-joint hand); #antialias asks for it.
    try {
      return new THREE.WebGLRenderer({ antialias: fragment.has('antialias'), preserveDrawingBuffer: true });
    } catch (error) {
      return null;
    }
  }

  // A DAE keeps its own materials (as rviz draws it), and takes the shape's where it has none; an STL, and an
  // OBJ (its material library is another file), take the shape's: the URDF's colour, else grey.
  const meshGeometries = robot.meshes.map((mesh) => {
    if (!mesh.format) return null;
    const bytes = decode(mesh.data, Uint8Array);
    if (mesh.format === 'stl') return { geometry: new THREE.STLLoader().parse(bytes.buffer) };
    if (mesh.format === 'obj') return { object: new THREE.OBJLoader().parse(new TextDecoder().decode(bytes)), own: false };
    const collada = new THREE.ColladaLoader().parse(new TextDecoder().decode(bytes), '');
    collada.scene.rotation.set(0, 0, 0);  // the URDF places the mesh in its link frame as written
    return { object: collada.scene, own: true };
  });

  function shapeObject(shape, material) {
    let object;
    if (shape.type === 'box') {
      object = new THREE.Mesh(new THREE.BoxBufferGeometry(shape.size[0], shape.size[1], shape.size[2]), material);
    } else if (shape.type === 'cylinder') {
      object = new THREE.Mesh(new THREE.CylinderBufferGeometry(shape.radius, shape.radius, shape.length, 24), material);
      object.rotation.x = Math.PI / 2;  // three's cylinders stand on y, URDF's on z
      const holder = new THREE.Group();
      holder.add(object);
      object = holder;
    } else if (shape.type === 'sphere') {
      object = new THREE.Mesh(new THREE.SphereBufferGeometry(shape.radius, 24, 16), material);
    } else {
      const mesh = meshGeometries[shape.mesh];
      if (!mesh) return null;
      object = mesh.geometry ? new THREE.Mesh(mesh.geometry, material) : mesh.object.clone();
      // ColladaLoader gives a part without a material of the file's an unnamed one; the ghost is all its own colour.
      const takesShapes = (part) => material.transparent || !mesh.own || !part.name;
      if (mesh.object) {
        object.traverse((child) => {
          if (!child.isMesh) return;
          child.material = Array.isArray(child.material)
            ? child.material.map((part) => (takesShapes(part) ? material : part))
            : takesShapes(child.material) ? material : child.material;
        });
      }
      const holder = new THREE.Group();
      object.scale.set(shape.scale[0], shape.scale[1], shape.scale[2]);
      holder.add(object);
      object = holder;
    }
    const placed = new THREE.Group();
    placed.matrixAutoUpdate = false;
    toMatrix4(shape.origin, placed.matrix);
    placed.add(object);
    return placed;
  }

  // One group per frame, placed by its pose each time the row changes.
  function robotModel(ghost) {
    const links = frames.map((frame) => {
      const link = new THREE.Group();
      link.matrixAutoUpdate = false;
      for (const shape of frame.shapes) {
        const colour = shape.rgba ? new THREE.Color(shape.rgba[0], shape.rgba[1], shape.rgba[2]) : new THREE.Color(0x8899aa);
        const material = ghost
          ? new THREE.MeshBasicMaterial({ color: 0x3366ff, transparent: true, opacity: 0.18, depthWrite: false })
          : new THREE.MeshLambertMaterial({ color: colour });
        const object = shapeObject(shape, material);
        if (object) link.add(object);
      }
      scene.add(link);
      return link;
    });
    return { links, poses: newPoses() };
  }
  const actual = robotModel(false);
  const ghost = robotModel(true);

  function place(model, q, offset) {
    forwardKinematics(q, offset, model.poses);
    model.links.forEach((link, i) => { toMatrix4(model.poses[i], link.matrix); link.matrixWorldNeedsUpdate = true; });
  }

  // The environment of the config: planes as squares around the robot, boxes, spheres, free objects.
  function environment(extent) {
    const material = new THREE.MeshLambertMaterial({ color: 0xb8a88a, transparent: true, opacity: 0.55, side: THREE.DoubleSide });
    const place12 = (object, pose) => { object.matrixAutoUpdate = false; toMatrix4(pose, object.matrix); };
    for (const plane of run.environment.planes) {
      const square = new THREE.Mesh(new THREE.PlaneBufferGeometry(2 * extent.radius, 2 * extent.radius), material);
      const normal = new THREE.Vector3().fromArray(plane.normal);
      square.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), normal);
      // The point of the plane nearest the robot's centre.
      const centre = extent.centre.clone();
      square.position.copy(centre.sub(normal.clone().multiplyScalar(normal.dot(extent.centre) - plane.offset)));
      scene.add(square);
    }
    for (const box of run.environment.boxes) {
      const mesh = new THREE.Mesh(new THREE.BoxBufferGeometry(box.size[0], box.size[1], box.size[2]), material);
      place12(mesh, box.pose);
      scene.add(mesh);
    }
    for (const sphere of run.environment.spheres) {
      const mesh = new THREE.Mesh(new THREE.SphereBufferGeometry(sphere.radius, 32, 16), material);
      mesh.position.fromArray(sphere.center);
      scene.add(mesh);
    }
    for (const object of run.environment.objects) {
      const geometry = object.shape === 'box'
        ? new THREE.BoxBufferGeometry(object.size[0], object.size[1], object.size[2])
        : new THREE.CylinderBufferGeometry(object.radius, object.radius, object.length, 24).rotateX(Math.PI / 2);
      const mesh = new THREE.Mesh(geometry, new THREE.MeshBasicMaterial({ color: 0x7a5230, wireframe: true }));
      place12(mesh, object.pose);
      scene.add(mesh);
    }
  }

  // The base plane z = 0 as a grid of 10^k m cells over the robot's extent, and the world's axes (x red, y
  // green, z blue) at the origin. The grid is drawn first and writes no depth: it hides nothing of the robot.
  function groundAndAxes(extent) {
    const cell = 10 ** Math.floor(Math.log10(extent.radius / 2));
    const cells = 2 * Math.ceil((Math.hypot(extent.centre.x, extent.centre.y) + extent.radius) / cell);
    const grid = new THREE.GridHelper(cells * cell, cells, 0xb4b4ae, 0xd4d4ce);
    grid.rotation.x = Math.PI / 2;  // three's grid lies in its x-z plane
    grid.material.depthWrite = false;
    grid.renderOrder = -1;
    scene.add(grid);
    scene.add(new THREE.AxesHelper(extent.radius / 3));
  }

  // ---- Paths, the force arrow, the whole hand's grasp triangle and object frame.
  const maxPathPoints = 20000;
  function pathLine(colour) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * maxPathPoints), 3));
    geometry.setDrawRange(0, 0);
    const line = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: colour }));
    line.frustumCulled = false;
    scene.add(line);
    return { line, rows: new Int32Array(maxPathPoints), count: 0 };
  }
  const desiredPath = pathLine(0x22aa22);
  const actualPaths = taskPoints.map(() => pathLine(0xdd2222));
  const pathPoses = newPoses();
  const taskBox = new THREE.Box3();  // of the paths over the whole run: what "Task" frames

  function rebuildPaths() {
    const stride = Math.max(1, Math.ceil(series.rows / maxPathPoints));
    const { q, xd } = series.arrays;
    const desired = desiredPath.line.geometry.attributes.position.array;
    let count = 0, desiredCount = 0;
    const point = new THREE.Vector3();
    taskBox.makeEmpty();
    for (let row = 0; row < series.rows && count < maxPathPoints; row += stride, ++count) {
      forwardKinematics(q, row * nq, pathPoses);
      actualPaths.forEach((path, k) => {
        const p = transformPoint(pathPoses[taskPoints[k].frame], taskPoints[k].point);
        path.line.geometry.attributes.position.array.set(p, 3 * count);
        path.rows[count] = row;
        taskBox.expandByPoint(point.fromArray(p));
      });
      if (!Number.isNaN(xd[6 * row])) {
        desired.set([xd[6 * row], xd[6 * row + 1], xd[6 * row + 2]], 3 * desiredCount);
        desiredPath.rows[desiredCount++] = row;
        taskBox.expandByPoint(point.fromArray(xd, 6 * row));
      }
    }
    for (const path of actualPaths) { path.count = count; path.line.geometry.attributes.position.needsUpdate = true; }
    desiredPath.count = desiredCount;
    desiredPath.line.geometry.attributes.position.needsUpdate = true;
  }

  // How much of a path is drawn: up to the current row.
  function drawPathTo(path, row) {
    let lo = 0, hi = path.count;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (path.rows[mid] <= row) lo = mid + 1; else hi = mid; }
    path.line.geometry.setDrawRange(0, lo);
  }

  const forceArrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, 0xee00ee);
  forceArrow.visible = false;
  for (const part of [forceArrow.line, forceArrow.cone]) { part.material.depthTest = false; part.renderOrder = 1; }  // on top
  scene.add(forceArrow);
  const forceScale = 0.02;  // m per N
  const sensorFrame = run.force_sensor ? frameIndex[run.force_sensor] : undefined;

  const wholeHand = run.task.kind === 'whole_hand';
  const triangle = new THREE.LineLoop(new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(9), 3)),
                                      new THREE.LineBasicMaterial({ color: 0xff8800 }));
  triangle.visible = wholeHand;
  triangle.frustumCulled = false;
  scene.add(triangle);
  function axes(size) {
    const object = new THREE.AxesHelper(size);
    object.matrixAutoUpdate = false;
    object.visible = false;
    scene.add(object);
    return object;
  }
  const objectFrame = axes(0.08), desiredObjectFrame = axes(0.05);

  function placePose(object, values, offset) {  // x, y, z, rotation vector
    const p = values.subarray(offset, offset + 6);
    if (Number.isNaN(p[0]) || Number.isNaN(p[3])) { object.visible = false; return; }
    const angle = Math.hypot(p[3], p[4], p[5]);
    const rotation = new THREE.Quaternion();
    if (angle > 0) rotation.setFromAxisAngle(new THREE.Vector3(p[3] / angle, p[4] / angle, p[5] / angle), angle);
    object.matrix.compose(new THREE.Vector3(p[0], p[1], p[2]), rotation, new THREE.Vector3(1, 1, 1));
    object.matrixWorldNeedsUpdate = true;
    object.visible = true;
  }

  // ---- Time, rows and what the page shows at a row.
  const player = { time: 0, row: -1, playing: false, speed: 1, following: run.live };
  const status = document.getElementById('status');
  const scrub = document.getElementById('scrub');
  const framesElement = document.getElementById('handarm-frames');

  function rowAt(time) {  // the last row at or before `time`
    const t = series.arrays.t;
    let lo = 0, hi = series.rows;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (t[mid] <= time) lo = mid + 1; else hi = mid; }
    return Math.max(0, lo - 1);
  }

  function textAt(changes, row) {
    let text = '';
    for (const [start, value] of changes) { if (start > row) break; text = value; }
    return text;
  }

  const fixed = (value, digits) => (Number.isNaN(value) ? '–' : value.toFixed(digits));

  function showRow(row) {
    const a = series.arrays;
    place(actual, a.q, row * nq);
    ghost.links.forEach((link) => { link.visible = !Number.isNaN(a.q_command[row * nq]); });
    if (!Number.isNaN(a.q_command[row * nq])) place(ghost, a.q_command, row * nq);
    actualPaths.forEach((path) => drawPathTo(path, row));
    drawPathTo(desiredPath, row);
    const f = [a.force[3 * row], a.force[3 * row + 1], a.force[3 * row + 2]];
    const magnitude = Math.hypot(f[0], f[1], f[2]);
    forceArrow.visible = sensorFrame !== undefined && magnitude > 1e-6;
    if (forceArrow.visible) {
      const pose = actual.poses[sensorFrame];
      forceArrow.position.set(pose[9], pose[10], pose[11]);
      forceArrow.setDirection(new THREE.Vector3(f[0] / magnitude, f[1] / magnitude, f[2] / magnitude));
      forceArrow.setLength(Math.max(forceScale * magnitude, 0.01), 0.03, 0.015);
    }
    const tips = taskPoints.map((p) => transformPoint(actual.poses[p.frame], p.point));
    if (wholeHand) {
      triangle.geometry.attributes.position.array.set(tips.flat());
      triangle.geometry.attributes.position.needsUpdate = true;
      placePose(objectFrame, a.x, 6 * row);
      placePose(desiredObjectFrame, a.xd, 6 * row);
    }
    const alpha = [0, 1, 2].map((k) => fixed(a.alpha[3 * row + k], 3)).join(' ');
    status.textContent =
      `t ${a.t[row].toFixed(3)} s   row ${row + 1} / ${series.rows}\n` +
      `behaviour ${textAt(series.behaviour, row) || '–'}\nphase ${textAt(series.phase, row) || '–'}\n` +
      `α1 α2 α3 ${alpha}\n` +
      (sensorFrame !== undefined ? `force ${run.force_sensor} ${f.map((v) => fixed(v, 2)).join(' ')} N` +
        `${a.contact[row] > 0 ? ' (contact)' : ''}\n` : '') +
      `error ${fixed(a.error_mm[row], 3)} mm`;
    scrub.max = String(Math.max(0, series.rows - 1));
    scrub.value = String(row);
    drawCursors(row);
    exposeFrames(row);
  }

  // The frames' world positions (m) and their pixels in the view (from the top left), and the pixel box
  // [left, top, right, bottom] of the task's paths over the run (of their world box's corners), for scripts
  // and tests; without WebGL, no pixels.
  function exposeFrames(row) {
    const world = {};
    frames.forEach((frame, i) => { const pose = actual.poses[i]; world[frame.name] = [pose[9], pose[10], pose[11]]; });
    const drawn = { t: series.arrays.t[row], row, frames: world, canvas: null, canvas_left: null, pixels: null,
      paths: null };
    if (renderer) {
      camera.updateMatrixWorld();
      const width = renderer.domElement.width, height = renderer.domElement.height;
      const v = new THREE.Vector3();
      const pixel = ([x, y, z]) => {
        v.set(x, y, z).project(camera);
        return [(v.x + 1) / 2 * width, (1 - v.y) / 2 * height];
      };
      drawn.canvas = [width, height];
      drawn.canvas_left = renderer.domElement.getBoundingClientRect().left;
      drawn.pixels = {};
      for (const name in world) drawn.pixels[name] = pixel(world[name]);
      if (!taskBox.isEmpty()) {
        const { min, max } = taskBox;
        const corners = [];
        for (const x of [min.x, max.x]) {
          for (const y of [min.y, max.y]) for (const z of [min.z, max.z]) corners.push(pixel([x, y, z]));
        }
        const xs = corners.map((p) => p[0]), ys = corners.map((p) => p[1]);
        drawn.paths = [Math.min(...xs), Math.min(...ys), Math.max(...xs), Math.max(...ys)];
      }
    }
    framesElement.textContent = JSON.stringify(drawn);
  }
  // The pixels follow the camera: orbited, zoomed or framed.
  if (controls) controls.addEventListener('change', () => { if (player.row >= 0) exposeFrames(player.row); });

  // ---- Plots (canvas 2-D): drawn once into an image, the cursor over it. A curve is the column k of a
  // series `width` numbers a row. #solo=NAME, or a click on the name in the legend: the joints plot shows
  // that joint alone, on its own range.
  const palette = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22', '#17becf'];
  const jointColour = (k) => palette[k % palette.length];
  let solo = robot.joints.includes(fragment.get('solo')) ? fragment.get('solo') : null;
  const plots = [
    { name: 'error', canvas: document.getElementById('plot-error'),
      curves: () => [{ name: 'error', values: series.arrays.error_mm, width: 1, k: 0, colour: '#333' }] },
    { name: 'joints', canvas: document.getElementById('plot-joints'),
      curves: () => robot.joints
        .map((name, k) => ({ name, values: series.arrays.q, width: nq, k, colour: jointColour(k) }))
        .filter((curve) => solo === null || curve.name === solo) },
  ];
  const panelElement = document.getElementById('handarm-panel');
  const legend = document.getElementById('legend');
  const legendNames = robot.joints.map((name) => {
    const entry = legend.appendChild(document.createElement('span'));
    entry.textContent = name;
    entry.addEventListener('click', () => soloJoint(solo === name ? null : name));
    return entry;
  });
  paintLegend();

  function paintLegend() {  // the soloed joint in its colour, the others grey
    legendNames.forEach((entry, k) => {
      entry.style.color = solo === null || solo === robot.joints[k] ? jointColour(k) : '#ccc';
    });
  }

  function soloJoint(name) {
    solo = name;
    setFragment('solo', name);
    paintLegend();
    drawPlots();
    player.row = -1;  // the cursor drawn again, over the new image
  }

  function drawPlots() {
    plots.forEach(drawPlot);
    exposePanel();
  }

  // What the plots drew (their curves' names, the range) and where the panel, the plots and the legend's
  // names are in the page (px: left, top, right, bottom), for scripts and tests.
  function exposePanel() {
    const box = (element) => { const r = element.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; };
    panelElement.textContent = JSON.stringify({
      panel: box(document.getElementById('panel')), solo,
      plots: Object.fromEntries(plots.map((plot) => [plot.name, { ...plot.drawn, box: box(plot.canvas) }])),
      legend: legendNames.map((entry, k) => ({ name: robot.joints[k], box: box(entry), colour: entry.style.color })) });
  }

  function drawPlot(plot) {
    const { canvas } = plot;
    canvas.classList.add('plot');
    const image = plot.image || (plot.image = document.createElement('canvas'));
    image.width = canvas.width;
    image.height = canvas.height;
    const g = image.getContext('2d');
    g.fillStyle = '#fff';
    g.fillRect(0, 0, image.width, image.height);
    plot.drawn = { curves: [], span: null };
    const rows = series.rows;
    if (rows < 2) return;
    const curves = plot.curves();
    let lo = Infinity, hi = -Infinity;
    const stride = Math.max(1, Math.floor(rows / (4 * image.width)));
    for (const { values, width, k } of curves) {
      for (let row = 0; row < rows; row += stride) {
        const v = values[row * width + k];
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
    }
    if (!(hi >= lo)) return;
    if (hi - lo < 1e-12) { hi += 0.5; lo -= 0.5; }
    plot.drawn = { curves: curves.map((curve) => curve.name), span: [lo, hi] };
    const x = (row) => (row / (rows - 1)) * (image.width - 1);
    const y = (v) => image.height - 4 - ((v - lo) / (hi - lo)) * (image.height - 8);
    for (const { values, width, k, colour } of curves) {
      g.strokeStyle = colour;
      g.beginPath();
      let pen = false;
      for (let row = 0; row < rows; row += stride) {
        const v = values[row * width + k];
        if (Number.isNaN(v)) { pen = false; continue; }
        if (pen) g.lineTo(x(row), y(v)); else g.moveTo(x(row), y(v));
        pen = true;
      }
      g.stroke();
    }
    g.fillStyle = '#555';
    g.fillText(hi.toPrecision(3), 2, 10);
    g.fillText(lo.toPrecision(3), 2, image.height - 2);
  }

  function drawCursors(row) {
    for (const plot of plots) {
      const g = plot.canvas.getContext('2d');
      if (plot.image) g.drawImage(plot.image, 0, 0);
      const x = series.rows > 1 ? (row / (series.rows - 1)) * (plot.canvas.width - 1) : 0;
      g.strokeStyle = '#c00';
      g.beginPath();
      g.moveTo(x + 0.5, 0);
      g.lineTo(x + 0.5, plot.canvas.height);
      g.stroke();
    }
  }

  function seekRow(row) {
    player.following = false;
    player.time = series.arrays.t[Math.min(Math.max(row, 0), series.rows - 1)];
  }
  for (const plot of plots) {
    const seek = (event) => {
      if (event.buttons !== 1 && event.type !== 'click') return;
      const box = plot.canvas.getBoundingClientRect();
      seekRow(Math.round(((event.clientX - box.left) / box.width) * (series.rows - 1)));
    };
    plot.canvas.addEventListener('mousemove', seek);
    plot.canvas.addEventListener('click', seek);
  }
  scrub.addEventListener('input', () => seekRow(Number(scrub.value)));
  const playButton = document.getElementById('play');
  function setPlaying(playing) {
    player.playing = playing;
    playButton.textContent = playing ? 'Pause' : 'Play';
  }
  playButton.addEventListener('click', () => {
    if (!player.playing && series.rows > 0 && player.row >= series.rows - 1) player.time = series.arrays.t[0];
    player.following = false;
    setPlaying(!player.playing);
  });
  document.getElementById('speed').addEventListener('change', (event) => { player.speed = Number(event.target.value); });
  document.getElementById('png').addEventListener('click', () => {
    const link = document.createElement('a');
    link.download = `${run.run_id || run.scenario}-t${series.arrays.t[player.row].toFixed(3)}.png`;
    link.href = renderer.domElement.toDataURL('image/png');
    link.click();
  });
  // The task or the whole robot framed, by the buttons or the keys f and r; #frame=task opens on the task.
  function chooseFrame(task) {
    if (!renderer || !sceneReady) return;
    (task ? frameTask : frameRobot)();
    setFragment('frame', task ? 'task' : null);
  }
  document.getElementById('frame-task').addEventListener('click', () => chooseFrame(true));
  document.getElementById('frame-robot').addEventListener('click', () => chooseFrame(false));
  window.addEventListener('keydown', (event) => {
    if (!event.ctrlKey && !event.metaKey && !event.altKey && (event.key === 'f' || event.key === 'r')) {
      chooseFrame(event.key === 'f');
    }
  });

  // ---- Layout and the camera on the robot.
  // #size=WxH: a view of that many pixels whatever the window (the same pictures in any browser window).
  const fixedSize = (fragment.get('size') || '').match(/^(\d+)x(\d+)$/);
  function resize() {
    if (!renderer) return;
    const width = fixedSize ? Number(fixedSize[1]) : Math.max(container.clientWidth, 1);
    const height = fixedSize ? Number(fixedSize[2]) : Math.max(container.clientHeight, 1);
    renderer.setSize(width, height);
    camera.aspect = width / height;
    camera.updateProjectionMatrix();
  }
  window.addEventListener('resize', () => { resize(); exposePanel(); player.row = -1; });

  function extentOfRobot() {
    const box = new THREE.Box3();
    const poses = newPoses();
    const rows = series.rows;
    for (const row of rows > 0 ? [0, Math.floor(rows / 2), rows - 1] : []) {
      forwardKinematics(series.arrays.q, row * nq, poses);
      for (const pose of poses) box.expandByPoint(new THREE.Vector3(pose[9], pose[10], pose[11]));
    }
    return sphereAround(box, 0.1);
  }

  // A sphere around a box (at the origin where it is empty: three gives its centre and size as 0), of at least
  // `minimum` m before a margin.
  function sphereAround(box, minimum) {
    const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, minimum) * 1.15;
    return { centre: box.getCenter(new THREE.Vector3()), radius };
  }

  // The sphere filling the view's height, seen from where the camera looks from (at first, from the front
  // right above); the whole robot within the far plane.
  function frameCamera(extent) {
    const distance = extent.radius / Math.sin((camera.fov * Math.PI) / 360);
    const direction = camera.position.clone().sub(controls.target);
    if (direction.lengthSq() === 0) direction.set(0.55, -0.75, 0.45);
    camera.position.copy(extent.centre).add(direction.normalize().multiplyScalar(distance));
    camera.near = distance / 100;
    camera.far = distance * 10 + 2 * robotExtent.radius;
    camera.updateProjectionMatrix();
    controls.target.copy(extent.centre);
    controls.update();
  }
  const frameRobot = () => frameCamera(robotExtent);
  // The task's points and paths; a few cm at least, so that a point held still is not zoomed into.
  const frameTask = () => frameCamera(sphereAround(taskBox, 0.03));

  // ---- The loop: advance the time when playing, show the row at that time, count the frames drawn.
  const performanceElement = document.getElementById('handarm-performance');
  const counter = { frames: 0, since: performance.now(), fps: 0, total: 0 };
  let last = performance.now();
  function loop(now) {
    const elapsed = Math.min((now - last) / 1000, 0.25);
    last = now;
    if (series.rows > 0) {
      const a = series.arrays.t;
      if (player.following) player.time = a[series.rows - 1];
      else if (player.playing) player.time += elapsed * player.speed;
      if (player.time >= a[series.rows - 1] && player.playing) { player.time = a[series.rows - 1]; setPlaying(false); }
      const row = rowAt(player.time);
      if (row !== player.row) { player.row = row; showRow(row); }
    }
    if (renderer) {
      controls.update();
      renderer.render(scene, camera);
    }
    ++counter.frames;
    ++counter.total;
    if (now - counter.since >= 500 && !counter.benchmarked) {
      counter.fps = (1000 * counter.frames) / (now - counter.since);
      counter.frames = 0;
      counter.since = now;
      performanceElement.textContent = JSON.stringify({ fps: counter.fps, frames: counter.total, rows: series.rows,
        load_ms: loadMilliseconds });
    }
    requestAnimationFrame(loop);
  }

  // ---- Live: the rows the logger has written, asked for again from a few rows back (their other tables
  // may have come after their state).
  function follow() {
    fetch(`data?from=${Math.max(0, series.rows - 8)}`)
      .then((response) => response.json())
      .then((chunk) => {
        const grew = chunk.rows > series.rows || chunk.rows > 0;
        absorb(chunk);
        if (grew) { rebuildPaths(); drawPlots(); player.row = -1; }
        if (!sceneReady && series.rows > 0) setUpScene();
        if (!chunk.finished) setTimeout(follow, 250);
        else message.textContent = '';
      })
      .catch((error) => { message.textContent = `lost the run's server: ${error}`; setTimeout(follow, 1000); });
  }

  let sceneReady = false, robotExtent;
  function setUpScene() {
    sceneReady = true;
    robotExtent = extentOfRobot();
    environment(robotExtent);
    groundAndAxes(robotExtent);
    if (renderer) (fragment.get('frame') === 'task' ? frameTask : frameRobot)();
  }

  document.getElementById('title').textContent =
    `${run.scenario} · ${run.run_id || 'run'} · ${robot.name} (${nq} joints)` + (run.exit ? ` · ${run.exit}` : '') +
    (run.live ? ' · live' : '');
  resize();
  let loadMilliseconds = 0;
  if (run.live) {
    message.textContent = 'waiting for the run\'s first rows…';
    follow();
  } else {
    absorb(input.series);
    if (series.rows < run.expected_rows) {
      message.textContent = `the run logged ${series.rows} of ${run.expected_rows} rows` +
        (run.exit ? ` (${run.exit})` : ' (it did not finish)') + ': this shows what it logged';
    }
    rebuildPaths();
    drawPlots();
    setUpScene();
    player.time = fragment.has('t') ? Number(fragment.get('t')) : series.arrays.t[0];
    setPlaying(fragment.has('play'));
  }
  loadMilliseconds = performance.now();  // since the navigation started: the data's parse included
  requestAnimationFrame(loop);
  // Drawn once before the first frame, so that a script reading the page sees the row of its #t.
  if (series.rows > 0) {
    player.row = rowAt(player.time);
    showRow(player.row);
    if (renderer) renderer.render(scene, camera);
  }
  benchmark(fragment.get('bench'));

  // #bench=N (tools/bench_view.sh): N frames played through the run back to back, each a new row drawn
  // and finished on the GPU, timed by the browser's clock; the frame rate the page could keep.
  function benchmark(frames) {
    if (!frames || series.rows < 2 || !renderer) return;
    const count = Number(frames);
    const gl = renderer.getContext();
    const pixel = new Uint8Array(4);
    const start = performance.now();
    for (let i = 0; i < count; ++i) {
      player.row = Math.floor((i / count) * (series.rows - 1));
      showRow(player.row);
      renderer.render(scene, camera);
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);  // waits for the frame
    }
    const seconds = (performance.now() - start) / 1000;
    counter.benchmarked = true;
    document.getElementById('handarm-performance').textContent = JSON.stringify(
      { bench_frames: count, bench_fps: count / seconds, load_ms: loadMilliseconds, rows: series.rows, joints: nq });
  }
}());
