// cellplan plan viewer. Draws what `cellplan view` embedded (format cellplan.view/1): link poses were
// computed by the C++ kinematics at sampled times, so this page runs no kinematics of its own; it
// only interpolates between neighbouring samples (lerp + slerp). No network, no server.
(function () {
  'use strict';

  const phases = { script_start: performance.now() };
  const data = JSON.parse(document.getElementById('view-data').textContent);
  data.plan = data.plan || {};
  const F = data.frames.length;  // frames per sample (base .. flange, tcp)
  const TCP = F - 1;

  function floats(b64) {
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
    return new Float32Array(bytes.buffer, 0, bytes.length >> 2);
  }
  const samples = {
    n: data.samples.count, t: floats(data.samples.t), q: floats(data.samples.q), poses: floats(data.samples.poses),
  };
  const points = { n: data.points.count, t: floats(data.points.t), q: floats(data.points.q), qd: floats(data.points.qd) };
  const segs = data.segments;
  const T = data.duration_s;
  phases.data_decoded = performance.now();
  const DOF = data.robot.joint_names.length;
  // Playback state.
  let currentTime = 0, currentSegment = 0, playing = false, speed = 1, dirty = true;

  // Transfers by role (from their ends), then the linear moves of a pick (plan.json /2 kinds).
  const KIND_COLORS = {
    'to grasp': '#1f6feb', carry: '#e36209', 'put-back': '#bf3989', home: '#6e40c9', move: '#57606a',
    grasp_approach: '#54aeff', grasp_retreat: '#0550ae', put_approach: '#ffa657', put_retreat: '#9a6700',
  };
  const KIND_LABELS = { grasp_approach: 'grasp \u2193', grasp_retreat: 'grasp \u2191', put_approach: 'put \u2193', put_retreat: 'put \u2191' };
  const kindColor = (k) => KIND_COLORS[k] || '#57606a';
  const kindLabel = (k) => KIND_LABELS[k] || k;
  const JOINT_COLORS = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b'];
  const fmt = (x, d) => (x === undefined || x === null ? '–' : Number(x).toFixed(d === undefined ? 2 : d));

  // ---------- header ----------
  document.getElementById('title').textContent = data.title;
  document.title = data.title + ' · cellplan viewer';
  {
    const facts = document.getElementById('facts');
    const add = (label, value, cls) => {
      const s = document.createElement('span');
      s.className = 'fact';
      s.append(label + ' ');
      const b = document.createElement('b');
      b.textContent = value;
      if (cls) b.className = cls;
      s.append(b);
      facts.append(s, ' \u00a0 ');
    };
    add('status', data.status, 'status-' + data.status);
    add('robot', data.robot.model);
    const picked = data.workpieces.filter((w) => w.reachable).length;
    add('workpieces', picked + ' picked' + (data.workpieces.length > picked ? ', ' + (data.workpieces.length - picked) + ' unreachable' : ''));
    add('plan time', fmt(T, 2) + ' s');
    if (data.plan.motion_time_s !== undefined) add('motion', fmt(data.plan.motion_time_s, 2) + ' s');
    if (data.plan.timing_ms) add('planned in', fmt(data.plan.timing_ms.total, 0) + ' ms');
    if (data.plan.sequencing) add('solver', data.plan.sequencing.solver + (data.plan.sequencing.proven_optimal ? ' (optimal)' : ''));
  }

  // ---------- three.js scene (cell frame: z up, metres) ----------
  const sceneEl = document.getElementById('scene');
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0xe9ecef);
  sceneEl.prepend(renderer.domElement);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
  camera.up.set(0, 0, 1);
  const hemi = new THREE.HemisphereLight(0xffffff, 0x8a8f96, 0.75);
  hemi.position.set(0, 0, 1);  // sky above, in the z-up cell frame
  scene.add(hemi);
  const sun = new THREE.DirectionalLight(0xffffff, 0.55);
  sun.position.set(2, -3, 5);
  scene.add(sun);
  const fill = new THREE.DirectionalLight(0xffffff, 0.2);
  fill.position.set(-3, 2, 2);
  scene.add(fill);

  const matrixOf = (m) => new THREE.Matrix4().set(...m);  // row-major 4x4
  const geometryCache = new Map();

  function shapeGeometry(s) {
    switch (s.kind) {
      case 'box': return new THREE.BoxBufferGeometry(s.size[0], s.size[1], s.size[2]);
      case 'sphere': return new THREE.SphereBufferGeometry(s.radius, 24, 16);
      case 'cylinder': return new THREE.CylinderBufferGeometry(s.radius, s.radius, s.length, 32).rotateX(Math.PI / 2);
      case 'capsule': {
        // A lathe of the capsule's outline (three.js r111 has no capsule geometry), axis along z.
        const pts = [];
        const r = s.radius, h = s.length / 2, n = 10;
        for (let i = 0; i <= n; ++i) { const a = -Math.PI / 2 + (i / n) * (Math.PI / 2); pts.push(new THREE.Vector2(r * Math.cos(a), -h + r * Math.sin(a))); }
        for (let i = 0; i <= n; ++i) { const a = (i / n) * (Math.PI / 2); pts.push(new THREE.Vector2(r * Math.cos(a), h + r * Math.sin(a))); }
        return new THREE.LatheBufferGeometry(pts, 28).rotateX(Math.PI / 2);
      }
      case 'mesh': {
        if (geometryCache.has(s.mesh)) return geometryCache.get(s.mesh);
        const m = data.meshes[s.mesh];
        const g = new THREE.BufferGeometry();
        g.setAttribute('position', new THREE.BufferAttribute(floats(m.positions), 3));
        const idx = floats(m.indices);
        const index = m.vertices > 65535 ? new Uint32Array(idx.length) : new Uint16Array(idx.length);
        for (let i = 0; i < idx.length; ++i) index[i] = idx[i];
        g.setIndex(new THREE.BufferAttribute(index, 1));
        g.computeVertexNormals();
        geometryCache.set(s.mesh, g);
        return g;
      }
    }
    throw new Error('unknown shape kind ' + s.kind);
  }

  // A group of shapes, each placed by its pose (in the group's frame).
  function shapesGroup(shapes, material, userData) {
    const g = new THREE.Group();
    for (const s of shapes) {
      const mesh = new THREE.Mesh(shapeGeometry(s), material);
      mesh.matrixAutoUpdate = false;
      mesh.matrix.copy(matrixOf(s.pose));
      mesh.userData = userData;
      g.add(mesh);
    }
    return g;
  }

  const pickables = [];  // meshes with a hover text
  function markPickable(group) { group.traverse((o) => { if (o.isMesh) pickables.push(o); }); }

  const obstacleRoots = new Map();  // name -> group, for tests (projectObject)
  // Obstacles.
  const obstacleColors = [0xb8c2cc, 0xc9b99a, 0xa7c4a0, 0xb4a7d6, 0x9fc5e8, 0xd5a6bd];
  data.obstacles.forEach((o, i) => {
    const mesh = o.shapes.some((s) => s.kind === 'mesh');
    const mat = new THREE.MeshPhongMaterial({ color: obstacleColors[i % obstacleColors.length], shininess: 4,
      transparent: true, opacity: mesh ? 0.9 : 0.8, flatShading: mesh });
    const g = shapesGroup(o.shapes, mat, { hover: 'obstacle ' + o.name + (mesh ? ' (mesh)' : '') });
    scene.add(g);
    obstacleRoots.set(o.name, g);
    markPickable(g);
    const edges = new THREE.Group();
    for (const s of o.shapes) {
      if (s.kind === 'mesh') continue;
      const e = new THREE.LineSegments(new THREE.EdgesGeometry(shapeGeometry(s)), new THREE.LineBasicMaterial({ color: 0x6b7580 }));
      e.matrixAutoUpdate = false;
      e.matrix.copy(matrixOf(s.pose));
      edges.add(e);
    }
    scene.add(edges);
  });

  // Robot: per body, its collision shapes and (where the robot has them) its link meshes.
  const armMat = new THREE.MeshPhongMaterial({ color: 0x8fa3b8, shininess: 30 });
  const jointMat = new THREE.MeshPhongMaterial({ color: 0x3d4b5c, shininess: 30 });
  const gripperMat = new THREE.MeshPhongMaterial({ color: 0x2f3640, shininess: 30 });
  const visualMat = new THREE.MeshPhongMaterial({ color: 0xc7ced6, shininess: 30, flatShading: false });
  const robotBodies = [];
  data.bodies.forEach((b, i) => {
    if (b.group === 'held') return;  // the workpieces themselves are drawn when held
    const root = new THREE.Group();
    root.matrixAutoUpdate = false;
    const mat = b.group === 'gripper' ? gripperMat : (i % 2 ? jointMat : armMat);
    const hover = 'robot: ' + b.name;
    const collision = shapesGroup(b.collision, mat, { hover: hover + ' (collision model)' });
    const visual = b.visual ? shapesGroup(b.visual, visualMat, { hover: hover + ' (link mesh)' }) : null;
    root.add(collision);
    if (visual) root.add(visual);
    markPickable(root);
    scene.add(root);
    robotBodies.push({ body: b, root, collision, visual, closed: b.closed_pose ? matrixOf(b.closed_pose) : null,
      open: b.collision.length ? matrixOf(b.collision[0].pose) : new THREE.Matrix4() });
  });

  // Workpieces: on the tray, carried while held, left where they were put down.
  const typeByName = new Map(data.workpiece_types.map((t) => [t.name, t]));
  const heldOffset = new Map();
  for (const b of data.bodies) if (b.group === 'held') heldOffset.set(b.type, matrixOf(b.collision[0].pose));
  const wpMat = new THREE.MeshPhongMaterial({ color: 0xf2a33a, shininess: 20 });
  const wpDoneMat = new THREE.MeshPhongMaterial({ color: 0x3fa34d, shininess: 20 });
  const wpBadMat = new THREE.MeshPhongMaterial({ color: 0xd1242f, shininess: 20, transparent: true, opacity: 0.85 });
  const targetMat = new THREE.MeshBasicMaterial({ color: 0x3fa34d, wireframe: true, transparent: true, opacity: 0.35 });
  const workpieces = [];
  const targets = new THREE.Group();
  scene.add(targets);
  for (const w of data.workpieces) {
    const type = typeByName.get(w.type);
    if (!type || !w.pose) { workpieces.push({ w, root: null }); continue; }
    const root = new THREE.Group();
    root.matrixAutoUpdate = false;
    const shapesNoPose = type.shapes;
    const hover = w.reachable ? 'workpiece ' + w.id + ' (' + w.type + ')'
                              : 'workpiece ' + w.id + ': UNREACHABLE\n' + (w.reason || 'no reason given');
    const g = shapesGroup(shapesNoPose, w.reachable ? wpMat : wpBadMat, { hover });
    root.add(g);
    if (!w.reachable) {
      // A red ring around it, visible from afar.
      const ring = new THREE.Mesh(new THREE.TorusBufferGeometry(0.045, 0.004, 8, 40), new THREE.MeshBasicMaterial({ color: 0xd1242f }));
      ring.userData = { hover };
      root.add(ring);
    }
    root.matrix.copy(matrixOf(w.pose));
    markPickable(root);
    scene.add(root);
    if (w.reachable && w.target_pose) {
      const t = shapesGroup(shapesNoPose, targetMat, { hover: 'put-down target of ' + w.id });
      t.matrixAutoUpdate = false;
      t.matrix.copy(matrixOf(w.target_pose));
      targets.add(t);
    }
    workpieces.push({ w, root, group: g, offset: heldOffset.get(w.type) || new THREE.Matrix4(),
      start: matrixOf(w.pose), events: w.events.map((e) => ({ t: e.t, held: e.held, m: e.pose ? matrixOf(e.pose) : null })) });
  }

  // TCP trace: the whole plan faint, what has run so far bright; carrying in orange.
  const trace = new THREE.Group();
  scene.add(trace);
  let traceDone = null;
  {
    const pos = new Float32Array(samples.n * 3), col = new Float32Array(samples.n * 3);
    const segOf = new Int32Array(samples.n);
    segs.forEach((s, k) => { for (let i = 0; i < s.sample_count; ++i) segOf[s.first_sample + i] = k; });
    const c = new THREE.Color();
    for (let i = 0; i < samples.n; ++i) {
      const o = (i * F + TCP) * 7;
      pos.set([samples.poses[o], samples.poses[o + 1], samples.poses[o + 2]], i * 3);
      c.set(kindColor(segs[segOf[i]] ? segs[segOf[i]].kind : 'move'));
      col.set([c.r, c.g, c.b], i * 3);
    }
    const geo = new THREE.BufferGeometry();
    geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    geo.setAttribute('color', new THREE.BufferAttribute(col, 3));
    trace.add(new THREE.Line(geo, new THREE.LineBasicMaterial({ vertexColors: THREE.VertexColors, transparent: true, opacity: 0.22 })));
    traceDone = new THREE.Line(geo.clone(), new THREE.LineBasicMaterial({ vertexColors: THREE.VertexColors }));
    trace.add(traceDone);
  }
  const tcpMarker = new THREE.Mesh(new THREE.SphereBufferGeometry(0.008, 16, 12), new THREE.MeshBasicMaterial({ color: 0xd1242f }));
  tcpMarker.matrixAutoUpdate = false;
  scene.add(tcpMarker);

  // Floor grid in the z = 0 plane and the cell axes.
  {
    const grid = new THREE.GridHelper(4, 40, 0xc3c9d0, 0xd5dae0);
    grid.rotateX(Math.PI / 2);
    grid.position.z = -0.051;
    scene.add(grid);
    const axes = new THREE.AxesHelper(0.15);
    axes.position.z = 0.001;
    scene.add(axes);
  }

  // Camera framed on everything.
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  let frameAll = null;  // frames the whole cell; set below, called once the canvas has its size
  controls.enableDamping = false;
  controls.screenSpacePanning = true;
  {
    // Framed: where the work happens (the TCP's path, the workpieces, the robot's base), not every
    // obstacle (a tall mast or a big table would make the robot small); the user zooms out for those.
    const box = new THREE.Box3();
    scene.updateMatrixWorld(true);
    for (const wp of workpieces) if (wp.root) box.expandByObject(wp.root);
    for (let i = 0; i < samples.n; i += Math.max(1, samples.n >> 10)) {
      for (const f of [0, 2, 3, TCP]) {
        const o = (i * F + f) * 7;
        box.expandByPoint(new THREE.Vector3(samples.poses[o], samples.poses[o + 1], samples.poses[o + 2]));
      }
    }
    if (box.isEmpty()) scene.traverse((o) => { if (o.isMesh && o !== tcpMarker) box.expandByObject(o); });
    box.expandByScalar(0.08);
    const center = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3()).length() || 2;
    camera.near = size / 200;
    camera.far = size * 20;
    const dir = new THREE.Vector3(0.9, -1.25, 0.85).normalize();
    const corners = [];
    for (let i = 0; i < 8; ++i) {
      corners.push(new THREE.Vector3(i & 1 ? box.max.x : box.min.x, i & 2 ? box.max.y : box.min.y, i & 4 ? box.max.z : box.min.z));
    }
    // The distance at which every corner of the cell's box is inside the view (a few fixed-point steps).
    frameAll = () => {
      controls.target.copy(center);
      let dist = size;
      for (let it = 0; it < 8; ++it) {
        camera.position.copy(center).addScaledVector(dir, dist);
        camera.lookAt(center);
        camera.updateMatrixWorld(true);
        let m = 0;
        for (const c of corners) {
          const p = c.clone().project(camera);
          m = Math.max(m, p.z > 1 ? 2 : Math.max(Math.abs(p.x), Math.abs(p.y)));
        }
        dist *= Math.min(2, Math.max(0.5, m / 0.95));
      }
      controls.update();
      dirty = true;
    };
    document.getElementById('reset-view').addEventListener('click', () => frameAll());
    renderer.domElement.addEventListener('dblclick', () => frameAll());
  }
  controls.addEventListener('change', () => { dirty = true; });

  // ---------- state at a time ----------
  const tmpA = new THREE.Vector3(), tmpB = new THREE.Vector3(), qa = new THREE.Quaternion(), qb = new THREE.Quaternion();
  const frameMats = Array.from({ length: F }, () => new THREE.Matrix4());
  const one = new THREE.Vector3(1, 1, 1);

  // Index of the segment playing at t (during the dwell after segment k: -(k + 1)).
  function segmentAt(t) {
    let lo = 0, hi = segs.length - 1;
    if (!segs.length) return 0;
    if (t <= segs[0].t0) return 0;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (segs[mid].t0 <= t) lo = mid; else hi = mid - 1; }
    return t > segs[lo].t1 && lo + 1 < segs.length ? -(lo + 1) : lo;
  }

  function setFrames(t) {
    if (!samples.n) return;
    const k = segmentAt(t);
    const s = segs[k >= 0 ? k : -k - 1];
    let i = s.first_sample, j = i, u = 0;
    if (k < 0 || t >= s.t1) { i = j = s.first_sample + s.sample_count - 1; }
    else if (t > s.t0) {
      let lo = s.first_sample, hi = s.first_sample + s.sample_count - 1;
      while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (samples.t[mid] <= t) lo = mid; else hi = mid; }
      i = lo; j = hi;
      const span = samples.t[j] - samples.t[i];
      u = span > 0 ? Math.min(1, Math.max(0, (t - samples.t[i]) / span)) : 0;
    }
    for (let f = 0; f < F; ++f) {
      const a = (i * F + f) * 7, b = (j * F + f) * 7, P = samples.poses;
      tmpA.set(P[a], P[a + 1], P[a + 2]); tmpB.set(P[b], P[b + 1], P[b + 2]);
      qa.set(P[a + 3], P[a + 4], P[a + 5], P[a + 6]); qb.set(P[b + 3], P[b + 4], P[b + 5], P[b + 6]);
      tmpA.lerp(tmpB, u);
      qa.slerp(qb, u);
      frameMats[f].compose(tmpA, qa, one);
    }
    return { i, j, u };
  }

  // The joints at t from the plan's own points (for the readout), linear between points.
  function jointsAt(t) {
    const out = new Array(DOF).fill(0);
    if (!points.n) return out;
    let lo = 0, hi = points.n - 1;
    if (t <= points.t[0]) hi = 0;
    else if (t >= points.t[hi]) lo = hi;
    else while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (points.t[mid] <= t) lo = mid; else hi = mid; }
    const span = points.t[hi] - points.t[lo];
    const u = span > 0 ? (t - points.t[lo]) / span : 0;
    for (let d = 0; d < DOF; ++d) out[d] = points.q[lo * DOF + d] * (1 - u) + points.q[hi * DOF + d] * u;
    return out;
  }

  function holdingAt(t) {
    // The gripper acts in the dwell before a segment: from then on it is as that segment holds it.
    const k = segmentAt(t);
    const s = k >= 0 ? segs[k] : segs[-k];
    return s ? s.holding : null;
  }

  let geometryMode = 'collision';
  const m4 = new THREE.Matrix4();

  function applyTime(t) {
    currentTime = Math.min(Math.max(t, 0), T);
    setFrames(currentTime);
    const holding = holdingAt(currentTime);
    for (const rb of robotBodies) {
      rb.root.matrix.copy(frameMats[rb.body.frame]);
      rb.root.matrixWorldNeedsUpdate = true;
      // Fingers: open or closed as planned. The collision shape's pose is the open one.
      if (rb.closed) {
        const closedNow = !!holding;
        rb.collision.children[0].matrix.copy(closedNow ? rb.closed : rb.open);
      }
      rb.collision.visible = geometryMode === 'collision' || !rb.visual;
      if (rb.visual) rb.visual.visible = geometryMode === 'visual';
    }
    for (const wp of workpieces) {
      if (!wp.root || !wp.w.reachable) continue;
      let state = null;
      for (const e of wp.events) { if (e.t <= currentTime) state = e; else break; }
      if (!state) wp.root.matrix.copy(wp.start);
      else if (state.held) wp.root.matrix.multiplyMatrices(frameMats[TCP], wp.offset);
      else wp.root.matrix.copy(state.m);
      const done = state && !state.held;
      wp.group.children.forEach((c) => { c.material = done ? wpDoneMat : wpMat; });
      wp.root.matrixWorldNeedsUpdate = true;
    }
    tcpMarker.matrix.copy(frameMats[TCP]);
    tcpMarker.matrixWorldNeedsUpdate = true;
    const k = segmentAt(currentTime);
    const seg = k >= 0 ? k : -k - 1;
    // Trace drawn up to the current sample.
    if (segs.length) {
      const s = segs[seg];
      let upto = s.first_sample;
      while (upto + 1 < s.first_sample + s.sample_count && samples.t[upto + 1] <= currentTime) ++upto;
      traceDone.geometry.setDrawRange(0, upto + 1);
    }
    if (seg !== currentSegment) { currentSegment = seg; onSegmentChange(); }
    updateReadout(k);
    dirty = true;
  }

  // ---------- readout ----------
  const nowEl = document.getElementById('now');
  const clockEl = document.getElementById('clock');
  function updateReadout(k) {
    const seg = segs[k >= 0 ? k : -k - 1];
    const q = jointsAt(currentTime);
    nowEl.textContent = '';
    const line = (text, bold) => { const d = document.createElement('div'); d.textContent = text; if (bold) d.style.fontWeight = '600'; nowEl.append(d); };
    if (seg) {
      line('segment ' + (seg.index + 1) + '/' + segs.length + (k < 0 ? ' · dwell' : '') + ': ' + seg.from + ' → ' + seg.to, true);
      line(seg.kind + ' · ' + (seg.planner || '?') + (seg.holding ? ' · holding ' + seg.holding : ' · gripper open'));
    }
    line('q = [' + q.map((x) => x.toFixed(2)).join(', ') + '] rad');
    clockEl.textContent = fmt(currentTime, 2) + ' / ' + fmt(T, 2) + ' s';
  }

  // ---------- segment list ----------
  const tbody = document.querySelector('#segments tbody');
  const rows = [];
  document.getElementById('segment-count').textContent = segs.length + ' segments';
  segs.forEach((s, k) => {
    const tr = document.createElement('tr');
    tr.dataset.index = k;
    const td = (text, cls, title) => { const c = document.createElement('td'); c.textContent = text; if (cls) c.className = cls; if (title) c.title = title; tr.append(c); return c; };
    td(String(k + 1), 'num');
    td(s.from + ' → ' + s.to, 'fromto', s.from + ' → ' + s.to + (s.holding ? ' (holding ' + s.holding + ')' : ''));
    const kc = td('', '');
    const badge = document.createElement('span');
    badge.className = 'kind';
    badge.style.background = kindColor(s.kind);
    badge.textContent = kindLabel(s.kind);
    badge.title = s.kind;
    kc.append(badge);
    td(s.planner || '–', 'planner');
    td(fmt(s.t1 - s.t0, 2), 'num', 'motion ' + fmt(s.t1 - s.t0, 3) + ' s, then dwell ' + fmt(s.dwell_after_s, 3) + ' s');
    tr.addEventListener('click', () => { seek(s.t0); });
    tbody.append(tr);
    rows.push(tr);
  });

  // ---------- workpiece list ----------
  {
    const wb = document.querySelector('#workpieces tbody');
    const bad = data.workpieces.filter((w) => !w.reachable);
    document.getElementById('workpiece-count').textContent = data.workpieces.length + (bad.length ? ' (' + bad.length + ' unreachable)' : '');
    const ordered = bad.concat(data.workpieces.filter((w) => w.reachable));
    for (const w of ordered) {
      const tr = document.createElement('tr');
      const a = document.createElement('td'); a.textContent = w.id;
      const b = document.createElement('td');
      if (w.reachable) {
        const ev = w.events.find((e) => e.held);
        b.textContent = ev ? 'picked at ' + fmt(ev.t, 1) + ' s' : 'planned';
        tr.style.cursor = 'pointer';
        if (ev) tr.addEventListener('click', () => seek(ev.t));
      } else {
        b.textContent = 'unreachable: ' + (w.reason || '?') + (w.pose ? '' : ' (pose unknown: pass --task)');
        b.className = 'bad';
      }
      tr.append(a, b);
      wb.append(tr);
    }
  }

  // ---------- timeline ----------
  const timeline = document.getElementById('timeline');
  function drawTimeline() {
    const ctx = timeline.getContext('2d');
    const w = timeline.clientWidth, h = timeline.clientHeight, dpr = window.devicePixelRatio || 1;
    if (timeline.width !== Math.round(w * dpr)) { timeline.width = Math.round(w * dpr); timeline.height = Math.round(h * dpr); }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, w, h);
    const x = (t) => (T > 0 ? (t / T) * (w - 2) + 1 : 1);
    ctx.fillStyle = '#e6e9ed';
    ctx.fillRect(0, 8, w, h - 16);
    segs.forEach((s, k) => {
      ctx.fillStyle = kindColor(s.kind);
      ctx.globalAlpha = k === currentSegment ? 1 : 0.55;
      ctx.fillRect(x(s.t0), 8, Math.max(1, x(s.t1) - x(s.t0)), h - 16);
      ctx.globalAlpha = 1;
      ctx.fillStyle = '#ffffff';
      ctx.fillRect(x(s.t0), 8, 1, h - 16);  // boundary
    });
    ctx.fillStyle = '#1f2933';
    const px = x(currentTime);
    ctx.fillRect(px - 1, 2, 2, h - 4);
    ctx.beginPath(); ctx.moveTo(px - 5, 0); ctx.lineTo(px + 5, 0); ctx.lineTo(px, 6); ctx.fill();
  }
  function timeFromEvent(e) {
    const r = timeline.getBoundingClientRect();
    return Math.min(1, Math.max(0, (e.clientX - r.left - 1) / (r.width - 2))) * T;
  }
  let scrubbing = false;
  timeline.addEventListener('pointerdown', (e) => { scrubbing = true; timeline.setPointerCapture(e.pointerId); seek(timeFromEvent(e)); });
  timeline.addEventListener('pointermove', (e) => {
    if (scrubbing) seek(timeFromEvent(e));
    const t = timeFromEvent(e), k = segmentAt(t), s = segs[k >= 0 ? k : -k - 1];
    if (s) showTooltip(e, 'segment ' + (s.index + 1) + ': ' + s.from + ' → ' + s.to + '\n' + s.kind + ', ' + (s.planner || '?') + ', ' + fmt(s.t1 - s.t0, 2) + ' s');
  });
  timeline.addEventListener('pointerup', () => { scrubbing = false; });
  timeline.addEventListener('pointerleave', hideTooltip);

  // ---------- charts ----------
  const scopeSel = document.getElementById('chart-scope');
  scopeSel.addEventListener('change', () => { chartsDirty = true; });
  let chartsDirty = true;

  function chartRange() {
    if (scopeSel.value === 'segment' && segs[currentSegment]) {
      const s = segs[currentSegment];
      return { t0: s.t0, t1: Math.max(s.t1, s.t0 + 1e-3), p0: s.first_point, p1: s.first_point + s.point_count };
    }
    return { t0: 0, t1: Math.max(T, 1e-3), p0: 0, p1: points.n };
  }

  function prepCanvas(c) {
    const w = c.clientWidth, h = c.clientHeight, dpr = window.devicePixelRatio || 1;
    if (c.width !== Math.round(w * dpr) || c.height !== Math.round(h * dpr)) { c.width = Math.round(w * dpr); c.height = Math.round(h * dpr); }
    const ctx = c.getContext('2d');
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, w, h);
    ctx.font = '10px system-ui, sans-serif';
    return { ctx, w, h };
  }

  function niceTicks(lo, hi, n) {
    const span = hi - lo || 1, step0 = span / n, mag = Math.pow(10, Math.floor(Math.log10(step0)));
    const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= step0 * 0.6) || step0;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9; v += step) out.push(Math.abs(v) < 1e-12 ? 0 : v);
    return out;
  }

  // A line chart of one per-joint array (q or qd) over the range; `limits` draws ±limits dashed.
  function lineChart(canvas, values, limits, legend) {
    const { ctx, w, h } = prepCanvas(canvas);
    const L = 36, R = 8, Tp = legend ? 38 : 24, B = 18;
    const r = chartRange();
    let lo = Infinity, hi = -Infinity;
    for (let p = r.p0; p < r.p1; ++p) for (let d = 0; d < DOF; ++d) { const v = values[p * DOF + d]; if (v < lo) lo = v; if (v > hi) hi = v; }
    if (limits) for (const v of limits) { lo = Math.min(lo, -v); hi = Math.max(hi, v); }
    if (!(lo < hi)) { lo = -1; hi = 1; }
    const pad = (hi - lo) * 0.05; lo -= pad; hi += pad;
    const X = (t) => L + ((t - r.t0) / (r.t1 - r.t0)) * (w - L - R);
    const Y = (v) => Tp + (1 - (v - lo) / (hi - lo)) * (h - Tp - B);
    ctx.strokeStyle = '#eef0f2'; ctx.fillStyle = '#66717d'; ctx.lineWidth = 1;
    for (const v of niceTicks(lo, hi, 4)) { ctx.beginPath(); ctx.moveTo(L, Y(v)); ctx.lineTo(w - R, Y(v)); ctx.stroke(); ctx.fillText(v.toFixed(1), 4, Y(v) + 3); }
    const tt = niceTicks(r.t0, r.t1, 6);
    const td = tt.length > 1 ? Math.max(0, Math.ceil(-Math.log10(tt[1] - tt[0]) + 1e-9)) : 1;
    for (const t of tt) ctx.fillText(t.toFixed(td) + ' s', X(t) - 8, h - 5);
    // Segment boundaries.
    ctx.strokeStyle = '#d5dae0';
    for (const s of segs) if (s.t0 > r.t0 && s.t0 < r.t1) { ctx.beginPath(); ctx.moveTo(X(s.t0), Tp); ctx.lineTo(X(s.t0), h - B); ctx.stroke(); }
    if (limits) {
      ctx.setLineDash([4, 3]);
      const same = limits.every((v) => Math.abs(v - limits[0]) < 1e-9);
      (same ? [0] : limits.map((_, d) => d)).forEach((d) => {
        ctx.strokeStyle = same ? '#d1242f' : JOINT_COLORS[d % 6];
        for (const sign of [1, -1]) { ctx.beginPath(); ctx.moveTo(L, Y(sign * limits[d])); ctx.lineTo(w - R, Y(sign * limits[d])); ctx.stroke(); }
      });
      ctx.setLineDash([]);
    }
    // Joints: one polyline per segment (no line across the dwell between segments).
    const stride = Math.max(1, Math.floor((r.p1 - r.p0) / (2 * (w - L - R))));
    ctx.lineWidth = 1.3;
    for (let d = 0; d < DOF; ++d) {
      ctx.strokeStyle = JOINT_COLORS[d % 6];
      ctx.beginPath();
      for (const s of segs) {
        const a = Math.max(s.first_point, r.p0), b = Math.min(s.first_point + s.point_count, r.p1);
        if (a >= b) continue;
        for (let p = a; p < b; p += (p + stride < b - 1 ? stride : 1)) {
          const px = X(points.t[p]), py = Y(values[p * DOF + d]);
          if (p === a) ctx.moveTo(px, py); else ctx.lineTo(px, py);
        }
      }
      ctx.stroke();
    }
    // Playhead.
    if (currentTime >= r.t0 && currentTime <= r.t1) { ctx.strokeStyle = '#1f2933'; ctx.lineWidth = 1; ctx.beginPath(); ctx.moveTo(X(currentTime), Tp); ctx.lineTo(X(currentTime), h - B); ctx.stroke(); }
    if (legend) {
      let lx = L;
      data.robot.joint_names.forEach((n, d) => {
        const label = n.replace(/_joint$/, '');
        ctx.fillStyle = JOINT_COLORS[d % 6]; ctx.fillRect(lx, 26, 8, 3);
        ctx.fillStyle = '#444'; ctx.fillText(label, lx + 10, 30);
        lx += ctx.measureText(label).width + 16;
      });
    }
  }

  const bars = document.getElementById('chart-bars');
  let barLayout = null;
  function barChart() {
    const { ctx, w, h } = prepCanvas(bars);
    const L = 30, R = 8, Tp = 38, B = 18;
    let hi = 0;
    for (const s of segs) hi = Math.max(hi, s.t1 - s.t0 + s.dwell_after_s);
    hi = hi > 0 ? hi * 1.08 : 1;
    const Y = (v) => Tp + (1 - v / hi) * (h - Tp - B);
    ctx.strokeStyle = '#eef0f2'; ctx.fillStyle = '#66717d';
    for (const v of niceTicks(0, hi, 4)) { ctx.beginPath(); ctx.moveTo(L, Y(v)); ctx.lineTo(w - R, Y(v)); ctx.stroke(); ctx.fillText(v.toFixed(1), 4, Y(v) + 3); }
    const bw = (w - L - R) / Math.max(1, segs.length);
    segs.forEach((s, k) => {
      const x = L + k * bw, m = s.t1 - s.t0, gap = Math.max(1, bw * 0.15);
      ctx.fillStyle = kindColor(s.kind);
      ctx.globalAlpha = k === currentSegment ? 1 : 0.7;
      ctx.fillRect(x + gap / 2, Y(m), bw - gap, Y(0) - Y(m));
      ctx.fillStyle = '#9aa4ae';
      ctx.fillRect(x + gap / 2, Y(m + s.dwell_after_s), bw - gap, Y(m) - Y(m + s.dwell_after_s));
      ctx.globalAlpha = 1;
      if (k === currentSegment) { ctx.strokeStyle = '#1f2933'; ctx.strokeRect(x + gap / 2, Y(m + s.dwell_after_s), bw - gap, Y(0) - Y(m + s.dwell_after_s)); }
    });
    const step = Math.ceil(segs.length / Math.max(1, (w - L - R) / 22));
    ctx.fillStyle = '#66717d';
    for (let k = 0; k < segs.length; k += step) ctx.fillText(String(k + 1), L + k * bw + bw / 2 - 3, h - 5);
    // Legend.
    let lx = L;
    Object.keys(KIND_COLORS).filter((k) => segs.some((s) => s.kind === k)).concat(['dwell']).forEach((k) => {
      ctx.fillStyle = k === 'dwell' ? '#9aa4ae' : kindColor(k); ctx.fillRect(lx, 24, 8, 8); ctx.fillStyle = '#444'; ctx.fillText(kindLabel(k), lx + 10, 31); lx += ctx.measureText(kindLabel(k)).width + 14;
    });
    barLayout = { L, bw };
  }
  bars.addEventListener('click', (e) => {
    if (!barLayout) return;
    const r = bars.getBoundingClientRect(), k = Math.floor((e.clientX - r.left - barLayout.L) / barLayout.bw);
    if (segs[k]) seek(segs[k].t0);
  });
  bars.addEventListener('mousemove', (e) => {
    if (!barLayout) return;
    const r = bars.getBoundingClientRect(), k = Math.floor((e.clientX - r.left - barLayout.L) / barLayout.bw), s = segs[k];
    if (s) showTooltip(e, 'segment ' + (k + 1) + ' (' + s.kind + '): motion ' + fmt(s.t1 - s.t0, 3) + ' s, dwell ' + fmt(s.dwell_after_s, 3) + ' s');
    else hideTooltip();
  });
  bars.addEventListener('mouseleave', hideTooltip);

  const vmax = data.robot.v_max;
  function drawCharts() {
    lineChart(document.getElementById('chart-q'), points.q, null, true);
    lineChart(document.getElementById('chart-qd'), points.qd, vmax, false);
    barChart();
  }

  // ---------- hover ----------
  const tooltip = document.getElementById('tooltip');
  function showTooltip(e, text) {
    tooltip.textContent = text;
    tooltip.style.display = 'block';
    tooltip.style.left = Math.min(e.clientX + 14, window.innerWidth - 370) + 'px';
    tooltip.style.top = (e.clientY + 14) + 'px';
  }
  function hideTooltip() { tooltip.style.display = 'none'; }
  const raycaster = new THREE.Raycaster();
  const mouse = new THREE.Vector2();
  renderer.domElement.addEventListener('mousemove', (e) => {
    const r = renderer.domElement.getBoundingClientRect();
    mouse.set(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
    raycaster.setFromCamera(mouse, camera);
    const hit = raycaster.intersectObjects(pickables.filter((o) => o.visible && o.parent.visible && o.parent.parent && (o.parent.parent.visible !== false)), false)[0];
    if (hit && hit.object.userData.hover) showTooltip(e, hit.object.userData.hover); else hideTooltip();
  });
  renderer.domElement.addEventListener('mouseleave', hideTooltip);

  // ---------- controls ----------
  const playBtn = document.getElementById('play');
  function setPlaying(p) {
    playing = p && T > 0;
    if (playing && currentTime >= T) applyTime(0);
    playBtn.textContent = playing ? '❚❚ Pause' : '▶ Play';
  }
  playBtn.addEventListener('click', () => setPlaying(!playing));
  document.getElementById('speed').addEventListener('change', (e) => { speed = Number(e.target.value); });
  document.getElementById('show-trace').addEventListener('change', (e) => { trace.visible = e.target.checked; dirty = true; });
  document.getElementById('show-targets').addEventListener('change', (e) => { targets.visible = e.target.checked; dirty = true; });
  const visualRadio = document.getElementById('geom-visual');
  if (!data.has_visual_meshes) {
    visualRadio.disabled = true;
    const lab = document.getElementById('geom-visual-label');
    lab.classList.add('disabled');
    lab.title = 'The cell file gives no link meshes for this robot: the collision model is all there is to draw';
  }
  document.querySelectorAll('input[name=geom]').forEach((el) => el.addEventListener('change', (e) => { geometryMode = e.target.value; applyTime(currentTime); }));
  window.addEventListener('keydown', (e) => {
    if (e.target.tagName === 'SELECT' || e.target.tagName === 'INPUT') return;
    if (e.code === 'Space') { setPlaying(!playing); e.preventDefault(); }
    else if (e.code === 'ArrowRight' && segs[currentSegment + 1]) seek(segs[currentSegment + 1].t0);
    else if (e.code === 'ArrowLeft' && segs.length) seek(segs[Math.max(0, currentSegment - (currentTime > segs[currentSegment].t0 + 0.05 ? 0 : 1))].t0);
  });

  function onSegmentChange() {
    rows.forEach((r, k) => r.classList.toggle('current', k === currentSegment));
    if (document.getElementById('follow-list').checked && rows[currentSegment]) rows[currentSegment].scrollIntoView({ block: 'nearest' });
    chartsDirty = true;
  }

  function seek(t) { applyTime(t); chartsDirty = true; }

  function resize() {
    const w = sceneEl.clientWidth, h = sceneEl.clientHeight;
    renderer.setSize(w, h, false);
    renderer.domElement.style.width = '100%';
    renderer.domElement.style.height = '100%';
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
    dirty = true; chartsDirty = true;
  }
  window.addEventListener('resize', resize);

  let last = performance.now(), lastChart = 0;
  function frame(now) {
    const dt = Math.min(0.1, (now - last) / 1000);
    last = now;
    if (playing) {
      applyTime(currentTime + dt * speed);
      if (currentTime >= T) setPlaying(false);
    }
    if (dirty) { renderer.render(scene, camera); drawTimeline(); dirty = false; }
    // Charts follow the playhead a few times a second (they are the costlier redraw).
    if (chartsDirty || (playing && now - lastChart > 150)) { drawCharts(); chartsDirty = false; lastChart = now; }
    requestAnimationFrame(frame);
  }

  phases.scene_built = performance.now();
  resize();
  frameAll();
  onSegmentChange();
  applyTime(0);
  renderer.render(scene, camera);
  phases.first_render = performance.now();
  drawTimeline();
  drawCharts();
  dirty = false;
  chartsDirty = false;
  phases.charts_drawn = performance.now();
  setTimeout(() => { phases.first_task = performance.now(); }, 0);
  document.addEventListener('DOMContentLoaded', () => { phases.dom_content_loaded = performance.now(); });
  requestAnimationFrame(() => { phases.first_frame = performance.now(); });
  requestAnimationFrame(frame);

  // For tests and scripts: seek, render now, read state.
  window.cellplanViewer = {
    ready: true,
    loadMs: performance.now(),
    phases,
    duration: T,
    segmentCount: segs.length,
    errors: window.cellplanViewerErrors,
    seek(t) { seek(t); renderer.render(scene, camera); drawTimeline(); drawCharts(); dirty = false; chartsDirty = false; return currentTime; },
    state() { return { time: currentTime, segment: currentSegment, playing, holding: holdingAt(currentTime), rows: rows.length,
      currentRows: document.querySelectorAll('#segments tbody tr.current').length }; },
    setOption(name, value) {
      const el = document.getElementById(name);
      if (el.type === 'checkbox' || el.type === 'radio') el.checked = value; else el.value = value;
      el.dispatchEvent(new Event('change'));
      return true;
    },
    // Client coordinates of an obstacle's or a workpiece's centre (for hover tests).
    projectObject(name) {
      let obj = obstacleRoots.get(name);
      if (!obj) { const wp = workpieces.find((w) => w.w.id === name); obj = wp && wp.root; }
      if (!obj) return null;
      obj.updateMatrixWorld(true);
      const c = new THREE.Box3().setFromObject(obj).getCenter(new THREE.Vector3()).project(camera);
      const r = renderer.domElement.getBoundingClientRect();
      return { x: r.left + (c.x + 1) / 2 * r.width, y: r.top + (1 - c.y) / 2 * r.height };
    },
    tooltip() { return tooltip.style.display === 'none' ? '' : tooltip.textContent; },
    canvasRect() { const r = renderer.domElement.getBoundingClientRect(); return { x: r.left, y: r.top, width: r.width, height: r.height }; },
  };
})();
