// `.3dm` test models written with rhino3dm itself (for tests/node/rhino.test.mjs and
// tests/browser/rhino.test.mjs): each function takes the started rhino3dm module and returns the
// file's bytes.

const MM = 'Millimeters';

function newDoc(rh, units = MM) {
  const doc = new rh.File3dm();
  doc.settings().modelUnitSystem = rh.UnitSystem[units];
  doc.settings().modelAbsoluteTolerance = units === MM ? 0.01 : 1e-5;
  return doc;
}

function addLayer(rh, doc, name) {
  const l = new rh.Layer();
  l.name = name;
  return doc.layers().add(l);
}

function attrs(rh, layer) {
  const a = new rh.ObjectAttributes();
  a.layerIndex = layer;
  return a;
}

function mesh(rh, vertices, faces) {
  const m = new rh.Mesh();
  m.vertices().useDoublePrecisionVertices = true;
  for (const v of vertices) m.vertices().addPoint3d(v[0], v[1], v[2]);
  for (const f of faces) {
    if (f.length === 3) m.faces().addTriFace(...f); else m.faces().addQuadFace(...f);
  }
  m.normals().computeNormals();
  return m;
}

/// A grid mesh over f(x, y) → [x, y, z]: (n+1)² vertices, n² quads.
export function gridMesh(rh, n, f) {
  const v = [], q = [];
  for (let i = 0; i <= n; i++) for (let j = 0; j <= n; j++) v.push(f(i / n, j / n));
  for (let i = 0; i < n; i++) for (let j = 0; j < n; j++) q.push([i * (n + 1) + j, (i + 1) * (n + 1) + j, (i + 1) * (n + 1) + j + 1, i * (n + 1) + j + 1]);
  return { v, q, mesh: () => mesh(rh, v, q) };
}

/// A quarter cylinder of radius R and height H (mm) as an exact rational NURBS surface
/// (axis = z), and a k × k layout of closed polylines on it. Options: `layout: false` leaves
/// the layout out; `offset` lifts one corner off the surface; `open` leaves one polyline open;
/// `jitter` moves the first polyline's corners up by that much (mm); `circle` adds a circle to
/// the layout.
export function cylinderModel(rh, { R = 5000, H = 3000, k = 3, surfaceLayer = 'surface', layout = true, offset = 0, open = false, jitter = 0, circle = false } = {}) {
  const doc = newDoc(rh);
  const ls = addLayer(rh, doc, surfaceLayer), ll = addLayer(rh, doc, 'layout');
  const w = Math.SQRT1_2;
  const ns = rh.NurbsSurface.create(3, true, 3, 2, 3, 2);
  [0, 0, 1, 1].forEach((x, i) => ns.knotsU().set(i, x));
  [0, H].forEach((x, i) => ns.knotsV().set(i, x));
  [[R, 0, 1], [R, R, w], [0, R, 1]].forEach(([x, y, wt], i) => {
    for (const j of [0, 1]) ns.points().set(i, j, [x * wt, y * wt, j * H * wt, wt]);
  });
  doc.objects().add(ns, attrs(rh, ls));
  if (layout) {
    const at = (i, j) => [R * Math.cos((i / k) * Math.PI / 2), R * Math.sin((i / k) * Math.PI / 2), (j / k) * H];
    for (let i = 0; i < k; i++) for (let j = 0; j < k; j++) {
      const p = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
      if (offset && i === 1 && j === 1) p[2] = [p[2][0] * (1 + offset / R), p[2][1] * (1 + offset / R), p[2][2]];
      if (jitter && i === 0 && j === 0) for (const q of p) q[2] += jitter;
      doc.objects().add(new rh.PolylineCurve(open && i === 0 && j === 0 ? p : [...p, p[0]]), attrs(rh, ll));
    }
    if (circle) doc.objects().add(rh.ArcCurve.createFromCircle(new rh.Circle(100)), attrs(rh, ll));
  }
  return doc.toByteArray();
}

/// A ridge (two slopes of a roof meeting at x = 0, mm) as one mesh on `surface`, a 4 × 2 quad
/// layout mesh on `layout` whose middle line runs along the ridge, and that line on `sharp`.
/// `sharpOff` moves the sharp line off the layout corners.
export function ridgeModel(rh, { sharpOff = 0 } = {}) {
  const doc = newDoc(rh);
  const ls = addLayer(rh, doc, 'surface'), ll = addLayer(rh, doc, 'layout'), lsh = addLayer(rh, doc, 'sharp');
  const roof = (x, y) => [x, y, 800 - 0.4 * Math.abs(x)];
  const surf = gridMesh(rh, 40, (a, b) => roof(-2000 + 4000 * a, 2000 * b));
  doc.objects().add(surf.mesh(), attrs(rh, ls));
  const lay = gridMesh(rh, 4, (a, b) => roof(-2000 + 4000 * a, 2000 * b));
  doc.objects().add(lay.mesh(), attrs(rh, ll));
  doc.objects().add(new rh.PolylineCurve([roof(0, 0), roof(0, 1000), roof(sharpOff, 2000)]), attrs(rh, lsh));
  return doc.toByteArray();
}

/// Two meshes on the default layer, no role layers: a gently curved 30 × 30 surface (m) and a
/// 3 × 3 layout on it.
export function plainMeshesModel(rh, { units = 'Meters' } = {}) {
  const doc = newDoc(rh, units);
  const l = addLayer(rh, doc, 'Default');
  const f = (a, b) => [4 * a, 3 * b, 0.2 * Math.sin(a * 1.5)];
  doc.objects().add(gridMesh(rh, 3, f).mesh(), attrs(rh, l));
  doc.objects().add(gridMesh(rh, 30, f).mesh(), attrs(rh, l));
  return doc.toByteArray();
}

/// A mesh surface on `Surface` (capital S) and a layout mesh on `LAYOUT`, in centimetres, with a
/// `paths` polyline and an `occluders` mesh.
export function meshModel(rh) {
  const doc = newDoc(rh, 'Centimeters');
  const ls = addLayer(rh, doc, 'Surface'), ll = addLayer(rh, doc, 'LAYOUT');
  const lp = addLayer(rh, doc, 'paths'), lo = addLayer(rh, doc, 'occluders');
  const f = (a, b) => [600 * a, 0, 300 * b + 20 * Math.sin(a * 3)];
  doc.objects().add(gridMesh(rh, 24, f).mesh(), attrs(rh, ls));
  doc.objects().add(gridMesh(rh, 3, f).mesh(), attrs(rh, ll));
  doc.objects().add(new rh.PolylineCurve([[0, -1500, 0], [300, -1500, 0], [600, -1500, 0]]), attrs(rh, lp));
  doc.objects().add(gridMesh(rh, 1, (a, b) => [250 + 100 * a, -600, 100 * b]).mesh(), attrs(rh, lo));
  return doc.toByteArray();
}

/// A file with only a curve on `surface`, and one with nothing usable at all.
export function noSurfaceModel(rh) {
  const doc = newDoc(rh);
  const ls = addLayer(rh, doc, 'surface');
  addLayer(rh, doc, 'layout');
  doc.objects().add(new rh.PolylineCurve([[0, 0, 0], [1, 0, 0]]), attrs(rh, ls));
  return doc.toByteArray();
}

export function emptyModel(rh) {
  const doc = newDoc(rh);
  doc.objects().add(new rh.PolylineCurve([[0, 0, 0], [1, 0, 0]]), attrs(rh, addLayer(rh, doc, 'Default')));
  return doc.toByteArray();
}

/// A full cylinder (r = 5 m, h = 3 m) on `surface` as a brep or an extrusion (`capped`: with
/// its planar end caps, which are trimmed faces), and one closed polyline on it on `layout`.
export function solidModel(rh, { kind = 'brep', capped = false } = {}) {
  const doc = newDoc(rh);
  const ls = addLayer(rh, doc, 'surface'), ll = addLayer(rh, doc, 'layout');
  const cyl = new rh.Cylinder(new rh.Circle(5000), 3000);
  doc.objects().add(kind === 'brep' ? cyl.toBrep(capped, capped) : rh.Extrusion.createCylinderExtrusion(cyl, capped, capped), attrs(rh, ls));
  const at = (t, z) => [5000 * Math.cos(t), 5000 * Math.sin(t), z];
  doc.objects().add(new rh.PolylineCurve([at(0, 0), at(0.3, 0), at(0.3, 1000), at(0, 1000), at(0, 0)]), attrs(rh, ll));
  return doc.toByteArray();
}
