// The 3D view of `bigrasp db report --html` (docs/database.md, "Report"): three.js r111 (THREE,
// THREE.GLTFLoader, THREE.OrbitControls from Debian's libjs-three, copied beside index.html). Per
// object the report writes <stem>.glb.js (window.BIGRASP_GLB[stem] = base64 of its GLB: the object
// and, per grasp, a group node whose extras hold grasp_id: tools/grasp_gltf.h); index.html lists the
// objects and their grasps in window.BIGRASP_OBJECTS. Picking an object loads its GLB (a <script>
// tag: works from file://, where fetch does not); picking a grasp shows only that grasp's hands and
// contacts. Orbit: drag; zoom: wheel. window.bigraspViewer exposes the state for the page's test.
(function () {
  "use strict";
  const objects = window.BIGRASP_OBJECTS || [];
  window.BIGRASP_GLB = window.BIGRASP_GLB || {};
  const canvas = document.getElementById("bigrasp-canvas");
  const select = document.getElementById("bigrasp-object");
  const table = document.getElementById("bigrasp-grasps");
  const status = document.getElementById("bigrasp-status");
  const viewer = { ready: false, object: null, shown: null, grasps: [], error: null };
  window.bigraspViewer = viewer;
  if (!canvas || typeof THREE === "undefined" || !THREE.GLTFLoader || !THREE.OrbitControls) {
    viewer.error = "three.js did not load";
    if (status) status.textContent = viewer.error;
    return;
  }
  const renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(canvas.width, canvas.height, false);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf6f6f4);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x666655, 0.9));
  const sun = new THREE.DirectionalLight(0xffffff, 0.7);
  sun.position.set(1.5, 3, 2);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(40, canvas.width / canvas.height, 0.005, 50);
  const controls = new THREE.OrbitControls(camera, canvas);
  const render = function () { renderer.render(scene, camera); };
  controls.addEventListener("change", render);
  let root = null;
  let groups = {};

  function bytesOf(b64) {
    const s = atob(b64);
    const out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; ++i) out[i] = s.charCodeAt(i);
    return out.buffer;
  }

  function showGrasp(id) {
    Object.keys(groups).forEach(function (k) { groups[k].visible = String(k) === String(id); });
    Array.prototype.forEach.call(table.querySelectorAll("tr[data-grasp]"), function (tr) {
      tr.className = tr.getAttribute("data-grasp") === String(id) ? "picked" : "";
    });
    viewer.shown = id;
    render();
  }
  viewer.showGrasp = showGrasp;

  function fitCamera(node) {
    const box = new THREE.Box3().setFromObject(node);
    const size = box.getSize(new THREE.Vector3()).length();
    const centre = box.getCenter(new THREE.Vector3());
    controls.target.copy(centre);
    camera.position.copy(centre).add(new THREE.Vector3(0.9, 0.6, 1.1).normalize().multiplyScalar(Math.max(size, 0.05) * 1.6));
    camera.near = size / 100;
    camera.far = size * 100;
    camera.updateProjectionMatrix();
    controls.update();
  }

  function fillTable(entry) {
    table.innerHTML = "<tr><th>grasp</th><th>epsilon</th><th>holds</th></tr>";
    entry.grasps.forEach(function (g) {
      const tr = document.createElement("tr");
      tr.setAttribute("data-grasp", String(g.id));
      tr.innerHTML = "<td>" + g.id + "</td><td>" + g.epsilon.toFixed(4) + "</td><td>" + g.holds + "</td>";
      tr.addEventListener("click", function () { showGrasp(g.id); });
      table.appendChild(tr);
    });
  }

  function loadObject(index) {
    const entry = objects[index];
    viewer.ready = false;
    if (!window.BIGRASP_GLB[entry.stem]) {
      const tag = document.createElement("script");
      tag.src = entry.stem + ".glb.js";
      tag.onload = function () { loadObject(index); };
      tag.onerror = function () {
        viewer.error = "cannot load " + tag.src;
        status.textContent = viewer.error;
        console.error(viewer.error);
      };
      document.head.appendChild(tag);
      return;
    }
    new THREE.GLTFLoader().parse(bytesOf(window.BIGRASP_GLB[entry.stem]), "", function (gltf) {
      if (root) scene.remove(root);
      root = gltf.scene;
      scene.add(root);
      root.updateMatrixWorld(true);  // the z-up -> y-up root turn, before the bounds are measured
      groups = {};
      let object = null;
      root.traverse(function (n) {
        if (n.userData && n.userData.grasp_id !== undefined) groups[String(n.userData.grasp_id)] = n;
        if (n.name.indexOf("object") === 0 && n.isMesh) object = n;
      });
      fitCamera(object || root);
      fillTable(entry);
      viewer.object = entry.name;
      viewer.grasps = entry.grasps.map(function (g) { return g.id; });
      status.textContent = entry.name + ": " + entry.grasps.length + " grasps (best by epsilon); click one to see it";
      if (entry.grasps.length) showGrasp(entry.grasps[0].id); else render();
      viewer.ready = true;
    }, function (e) {
      viewer.error = "glTF: " + e;
      status.textContent = viewer.error;
      console.error(viewer.error);
    });
  }
  viewer.loadObject = loadObject;

  objects.forEach(function (o, i) {
    const opt = document.createElement("option");
    opt.value = String(i);
    opt.textContent = o.name;
    select.appendChild(opt);
  });
  select.addEventListener("change", function () { loadObject(Number(select.value)); });
  if (objects.length) loadObject(0);
})();
