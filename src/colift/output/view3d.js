// colift's 3-D view: the scene of colift.output.view3d drawn in meshcat's viewer, with a
// floor that takes shadows, the panel's path, a time slider and play/pause.
// window.colift: show(k), matrix(name), frames, t, s, play(), pause(), playing().
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("colift-scene").textContent);
  const THREE = MeshCat.THREE;
  const viewer = new MeshCat.Viewer(document.getElementById("colift-pane"));
  const F = data.t.length;

  function buffer(b64) {
    const raw = atob(b64);
    const out = new Uint8Array(raw.length);
    for (let i = 0; i < raw.length; i++) out[i] = raw.charCodeAt(i);
    return out.buffer;
  }
  const f32 = (b64) => new Float32Array(buffer(b64));

  const meshes = data.meshes.map((m) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.BufferAttribute(f32(m.vertices), 3));
    g.setIndex(new THREE.BufferAttribute(new Uint32Array(buffer(m.triangles)), 1));
    g.computeVertexNormals();
    return g;
  });

  function geometry(p) {
    if (p.shape === "mesh") return meshes[p.mesh];
    if (p.shape === "box") return new THREE.BoxGeometry(p.size[0], p.size[1], p.size[2]);
    if (p.shape === "sphere") return new THREE.SphereGeometry(p.size[0], 24, 16);
    const g = new THREE.CylinderGeometry(p.size[0], p.size[0], p.size[1], 32);
    g.rotateX(Math.PI / 2); // three.js cylinders run along y; ours along z
    return g;
  }

  const root = ["colift"];
  viewer.set_transform(root, data.display);
  const parts = {};
  for (const p of data.parts) {
    const material = new THREE.MeshPhongMaterial({
      color: p.color,
      shininess: 30,
      transparent: p.opacity < 1,
      opacity: p.opacity,
    });
    const mesh = new THREE.Mesh(geometry(p), material);
    mesh.castShadow = true;
    mesh.receiveShadow = true;
    const path = root.concat(p.name.split("/"));
    viewer.set_object(path, mesh);
    const poses = f32(p.poses);
    parts[p.name] = { node: viewer.scene_tree.find(path), poses: poses, n: poses.length / 16 };
  }

  // the panel frame's path, dashed
  const pg = new THREE.BufferGeometry();
  pg.setAttribute("position", new THREE.BufferAttribute(f32(data.path), 3));
  const line = new THREE.Line(pg, new THREE.LineDashedMaterial({ color: 0x555555, dashSize: 0.02, gapSize: 0.015 }));
  line.computeLineDistances();
  viewer.set_object(root.concat(["path"]), line);

  // a floor at z = 0 that takes the shadows of a light above the cell
  const c = data.centre, r = data.radius;
  const floor = new THREE.Mesh(
    new THREE.PlaneGeometry(8 * r, 8 * r),
    new THREE.MeshPhongMaterial({ color: 0xd5dae0 })
  );
  floor.receiveShadow = true;
  viewer.set_object(["floor"], floor);
  viewer.set_transform(["floor"], new THREE.Matrix4().makeTranslation(c[0], c[1], -0.002).toArray());
  const sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.set(c[0] + 0.6 * r, c[1] - 0.4 * r, c[2] + 4 * r);
  sun.target.position.set(c[0], c[1], 0);
  sun.castShadow = true;
  sun.shadow.mapSize.set(1024, 1024);
  Object.assign(sun.shadow.camera, { left: -2 * r, right: 2 * r, top: 2 * r, bottom: -2 * r, near: 0.1, far: 10 * r });
  const lights = new THREE.Group();
  lights.add(sun);
  lights.add(sun.target);
  viewer.set_object(["colift_light"], lights);

  // the camera looks at the cell's centre from the scene's direction, 2.2 radii away
  const toThree = (x, y, z) => new THREE.Vector3(x, z, -y); // meshcat's scene turns z up
  const target = toThree(c[0], c[1], c[2]);
  const d = data.camera, k = (2.2 * r) / Math.hypot(d[0], d[1], d[2]);
  viewer.camera.position.copy(toThree(c[0] + k * d[0], c[1] + k * d[1], c[2] + k * d[2]));
  viewer.controls.target.copy(target);
  viewer.controls.update();

  // the legend, the slider, the speeds
  const legend = document.getElementById("colift-legend");
  for (const rb of data.robots) {
    const span = document.createElement("span");
    span.innerHTML = "<b style='color:" + rb.color + "'>&#9632;</b> ";
    span.appendChild(document.createTextNode(rb.name));
    legend.appendChild(span);
  }
  const slider = document.getElementById("colift-slider");
  const clock = document.getElementById("colift-clock");
  const button = document.getElementById("colift-play");
  const speed = document.getElementById("colift-speed");
  slider.max = String(F - 1);
  const speeds = [1 / data.slow].concat(data.speeds.filter((v) => Math.abs(v - 1 / data.slow) > 1e-9));
  for (const v of speeds) {
    const o = document.createElement("option");
    o.value = String(v);
    o.textContent = (v === 1 ? "real time" : (1 / v).toFixed(1) + "x slower") + " (" + (data.T / v).toFixed(1) + " s)";
    speed.appendChild(o);
  }

  let current = 0;
  function show(k) {
    k = Math.max(0, Math.min(F - 1, Math.round(k)));
    current = k;
    for (const name in parts) {
      const p = parts[name];
      const j = p.n === 1 ? 0 : k;
      p.node.set_transform(p.poses.subarray(16 * j, 16 * j + 16));
    }
    slider.value = String(k);
    clock.textContent = "t = " + data.t[k].toFixed(3) + " s  s = " + data.s[k].toFixed(3);
    viewer.set_dirty();
  }

  let playing = false, startClock = 0, startTime = 0;
  function tick(now) {
    if (!playing) return;
    const tt = startTime + ((now - startClock) / 1000) * Number(speed.value);
    if (tt >= data.T) {
      show(F - 1);
      pause();
      return;
    }
    show((tt / data.T) * (F - 1));
    requestAnimationFrame(tick);
  }
  function play() {
    if (current >= F - 1) show(0);
    playing = true;
    startClock = performance.now();
    startTime = data.t[current];
    button.innerHTML = "&#10074;&#10074; pause";
    requestAnimationFrame(tick);
  }
  function pause() {
    playing = false;
    button.innerHTML = "&#9654; play";
  }
  button.addEventListener("click", () => (playing ? pause() : play()));
  slider.addEventListener("input", () => {
    pause();
    show(Number(slider.value));
  });
  speed.addEventListener("change", () => {
    if (playing) play();
  });

  show(0);
  window.colift = {
    show: show,
    play: play,
    pause: pause,
    playing: () => playing,
    frames: F,
    t: data.t,
    s: data.s,
    matrix: (name) => Array.from(parts[name].node.object.matrix.elements),
    viewer: viewer,
  };
})();
