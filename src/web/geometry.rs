//! Render geometry for the page, computed in the worker from a solution: flat `f32`/`u32`
//! arrays that cross to the page as transferable typed arrays (never JSON).
//!
//! Positions are relative to the model centre (so `f32` keeps millimetre precision on
//! buildings far from the origin); the centre itself goes as `f64`. Divergence per seam sample
//! is the distance between the report's two panel points; the kink is the evaluation's
//! ([`Solution::seam_kink_deg`]: the normals of the two panels there, each oriented to its
//! segment's side of F). Per-vertex scalar fields for the heat maps are
//! interpolated (inverse-distance weights) from the seam samples of the vertex's own panel —
//! importance from the per-sample kink limits — except deviation, which is measured at every
//! vertex against the reference surface (and taken from the last geometry of the same input
//! where a segment's panel mesh is the same, bit for bit: [`DeviationCache`]).

use glam::DVec3;
use js_sys::{Float32Array, Float64Array, Object, Reflect, Uint32Array, Uint8Array};
use wasm_bindgen::JsValue;

use crate::geom::sampling::Fan;
use crate::problem::Problem;
use crate::quality::metrics::MESH_RESOLUTION;

use crate::io::export::PanelMesh;
use crate::solve::Solution;
use crate::io::project::Project;
use crate::clock::Stopwatch;

/// Everything the renderer draws, flat.
#[derive(Default)]
pub struct RenderGeometry {
    /// Seconds [`build`] spent per part (seam samples, panel meshes and their fields, the
    /// reference surface), for the worker's timing report; not sent to the renderer.
    pub timing: Vec<(&'static str, f64)>,
    /// Panels whose vertices' deviations came from the [`DeviationCache`] (not sent either).
    pub reused: usize,
    pub centre: [f64; 3],
    pub radius: f64,
    /// xyz per vertex, relative to `centre`.
    pub positions: Vec<f32>,
    pub normals: Vec<f32>,
    /// Three per triangle, into `positions`.
    pub indices: Vec<u32>,
    /// The panel id of each triangle.
    pub tri_panel: Vec<u32>,
    /// Seam polylines as line segments: two xyz points per segment.
    pub seam_lines: Vec<f32>,
    /// 1 where the segment belongs to a sharp seam.
    pub seam_sharp: Vec<u8>,
    /// The cylinder and cone panels' axes ([`Report::axis_lines`]): two xyz points each.
    pub axis_lines: Vec<f32>,
    /// Per-vertex fields: divergence (mm), kink (deg), deviation (mm), importance (0..1, empty
    /// when the project has no importance).
    pub fields: Vec<(&'static str, Vec<f32>)>,
    /// Per seam sample, sorted ascending: divergence (mm, all seams) and kink (deg, non-sharp
    /// seams only), for the cumulative histograms.
    pub sample_divergence: Vec<f32>,
    pub sample_kink: Vec<f32>,
    pub surface_positions: Vec<f32>,
    pub surface_normals: Vec<f32>,
    pub surface_indices: Vec<u32>,
}

fn vertex_normals(pos: &[DVec3], tris: &[[u32; 3]]) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; pos.len()];
    for t in tris {
        let (a, b, c) = (pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
        let f = (b - a).cross(c - a);
        for &i in t {
            n[i as usize] += f;
        }
    }
    n.iter().map(|v| v.normalize_or_zero()).collect()
}

fn push3(v: &mut Vec<f32>, p: DVec3) {
    v.extend_from_slice(&[p.x as f32, p.y as f32, p.z as f32]);
}

/// The deviation at every vertex of the panel meshes last drawn for the loaded input, per
/// segment. A panel whose mesh comes out bit for bit as before takes its deviations from here
/// instead of a closest-point query against F per vertex, the bulk of [`build`]'s time: after
/// a kink change on `facade`, 147 of the 400 meshes are unchanged (`tests/node/determinism`),
/// and neighbouring frontier points shown one after another share panels too. The values are
/// the ones measuring again would give, so the geometry is the same either way. Held by the
/// worker's session and emptied when it loads another input.
#[derive(Default)]
pub struct DeviationCache {
    /// Model units per millimetre of the deviations kept (a deviation is F's distance in mm).
    mm: f64,
    /// Per segment: its panel mesh's vertices and their deviation (mm).
    by_segment: Vec<Option<(Vec<DVec3>, Vec<f32>)>>,
}

impl DeviationCache {
    /// Appends to `out` the deviation (mm) at each vertex of `positions`, the mesh of
    /// `segment`'s panel: from the cache where that mesh is the one measured before, else
    /// measured (and kept). Returns whether they came from the cache.
    /// `bound(j)` is at least vertex j's distance from F (model units), and speeds its search.
    fn extend(&mut self, problem: &Problem, segment: Option<usize>, positions: &[DVec3], mut bound: impl FnMut(usize) -> f64, out: &mut Vec<f32>) -> bool {
        let mm = problem.mm();
        if self.mm.to_bits() != mm.to_bits() || self.by_segment.len() != problem.segments.len() {
            *self = DeviationCache { mm, by_segment: vec![None; problem.segments.len()] };
        }
        let same = |kept: &[DVec3]| kept.len() == positions.len() && kept.iter().zip(positions).all(|(a, b)| a.to_array().map(f64::to_bits) == b.to_array().map(f64::to_bits));
        let slot = segment.and_then(|s| self.by_segment.get_mut(s));
        if let Some(Some((kept, dev))) = &slot {
            if same(kept) {
                out.extend_from_slice(dev);
                return true;
            }
        }
        let dev: Vec<f32> = positions.iter().enumerate().map(|(j, v)| (problem.surface.distance_below(*v, bound(j)) / mm) as f32).collect();
        out.extend_from_slice(&dev);
        if let Some(slot) = slot {
            *slot = Some((positions.to_vec(), dev));
        }
        false
    }
}

/// A seam sample for interpolation: where it is and its values.
struct Sample {
    at: DVec3,
    divergence: f64,
    kink: Option<f64>,
    importance: f64,
}

/// The inverse-distance-weighted divergence, kink and importance of `samples` at `p` (each
/// sample's weight computed once for the three).
fn idw(samples: &[&Sample], p: DVec3) -> [f32; 3] {
    let (mut w, mut div, mut imp) = (0.0, 0.0, 0.0);
    let (mut w_kink, mut kink) = (0.0, 0.0);
    for q in samples {
        let d2 = q.at.distance_squared(p).max(1e-12);
        let wi = 1.0 / (d2 * d2);
        w += wi;
        div += wi * q.divergence;
        imp += wi * q.importance;
        if let Some(k) = q.kink {
            w_kink += wi;
            kink += wi * k;
        }
    }
    let mean = |s: f64, w: f64| if w > 0.0 { (s / w) as f32 } else { 0.0 };
    [mean(div, w), mean(kink, w_kink), mean(imp, w)]
}

/// Per vertex of panel `pid`'s mesh, a bound of its distance from F (model units): its offset
/// from the panel's interior point beside it ([`Fan::nearest_interior`]), plus that point's
/// offset from the segment's sample it comes from, plus the sample's distance from F. Infinite
/// where the report holds no interior points for the panel.
fn deviation_bounds(problem: &Problem, sol: &Solution, pid: usize, positions: &[DVec3]) -> Vec<f64> {
    let none = || vec![f64::INFINITY; positions.len()];
    let (Some(panel), Some(interior)) = (sol.paneling.panels.get(pid), sol.report.interior_points.get(pid)) else { return none() };
    let seg = &problem.segments[panel.segment];
    let near = Fan::nearest_interior(seg.fan.corners.len(), MESH_RESOLUTION, seg.fan_resolution);
    if near.len() != positions.len() || interior.len() != seg.interior || near.iter().any(|&i| i >= seg.interior) {
        return none();
    }
    positions.iter().zip(&near).map(|(v, &i)| {
        let p = DVec3::from_array(interior[i]);
        v.distance(p) + p.distance(seg.points[i]) + seg.off_f[i]
    }).collect()
}

/// Builds the render geometry of `sol`, solved from `problem` (built from `project`); the
/// vertices' deviations come through `deviations` (the session's, for this input).
pub fn build(project: &Project, problem: &Problem, sol: &Solution, deviations: &mut DeviationCache) -> RenderGeometry {
    let clock = Stopwatch::start();
    let report = &sol.report;
    let panels: &[PanelMesh] = &sol.panel_meshes;
    let mm = problem.mm();
    let surf = project.surface_vertices();
    let (c, mut g) = framed(surf.iter().chain(panels.iter().flat_map(|m| m.positions.iter())));

    let normals: Vec<Vec<DVec3>> = panels.iter().map(|m| vertex_normals(&m.positions, &m.triangles)).collect();
    let importance = project.importance.as_ref().map(|i| (i.kink_min_deg, i.kink_max_deg));
    let mut samples: Vec<Vec<Sample>> = (0..panels.len()).map(|_| Vec::new()).collect();
    let mut any_importance = false;
    for (s, kinks) in report.seams.iter().zip(&sol.seam_kink_deg) {
        let [pi, pj] = s.panels;
        for k in 0..s.curve_points.len() {
            let a = DVec3::from_array(s.points_i[k]);
            let b = DVec3::from_array(s.points_j[k]);
            let kink = if s.sharp { None } else { kinks.get(k).copied() };
            let imp = match (importance, s.kink_limit_deg.as_ref().and_then(|l| l.get(k))) {
                (Some((lo, hi)), Some(lim)) if hi > lo => {
                    any_importance = true;
                    ((hi - lim) / (hi - lo)).clamp(0.0, 1.0)
                }
                _ => 0.0,
            };
            let at = DVec3::from_array(s.curve_points[k]);
            g.sample_divergence.push((a.distance(b) / mm) as f32);
            if let Some(kk) = kink {
                g.sample_kink.push(kk as f32);
            }
            for p in [pi, pj] {
                if p < samples.len() {
                    samples[p].push(Sample { at, divergence: a.distance(b) / mm, kink, importance: imp });
                }
            }
        }
    }
    let t_seams = clock.seconds();
    let (mut div, mut kink, mut dev, mut imp) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (pid, m) in panels.iter().enumerate() {
        let base = (g.positions.len() / 3) as u32;
        let own: Vec<&Sample> = samples[pid].iter().collect();
        let segment = sol.paneling.panels.get(pid).map(|p| p.segment);
        // The bounds only where the deviations are measured (the cache has none for this mesh).
        let mut bounds = None;
        let bound = |j: usize| bounds.get_or_insert_with(|| deviation_bounds(problem, sol, pid, &m.positions))[j];
        g.reused += deviations.extend(problem, segment, &m.positions, bound, &mut dev) as usize;
        for (v, n) in m.positions.iter().zip(&normals[pid]) {
            push3(&mut g.positions, *v - c);
            push3(&mut g.normals, *n);
            let [d, k, i] = idw(&own, *v);
            div.push(d);
            kink.push(k);
            imp.push(i);
        }
        for t in &m.triangles {
            g.indices.extend(t.iter().map(|i| base + i));
            g.tri_panel.push(pid as u32);
        }
    }
    g.fields = vec![("divergence", div), ("kink", kink), ("deviation", dev), ("importance", if any_importance { imp } else { vec![] })];
    for s in &report.seams {
        for w in s.curve_points.windows(2) {
            push3(&mut g.seam_lines, DVec3::from_array(w[0]) - c);
            push3(&mut g.seam_lines, DVec3::from_array(w[1]) - c);
            g.seam_sharp.push(s.sharp as u8);
        }
    }
    for (_, a, b) in report.axis_lines() {
        push3(&mut g.axis_lines, DVec3::from_array(a) - c);
        push3(&mut g.axis_lines, DVec3::from_array(b) - c);
    }
    // Sorted, so the page draws the cumulative histograms without sorting on its main thread.
    g.sample_divergence.sort_by(f32::total_cmp);
    g.sample_kink.sort_by(f32::total_cmp);
    let t_panels = clock.seconds();
    g.set_surface(project, c);
    g.timing = vec![("seams", t_seams), ("panels", t_panels - t_seams), ("surface", clock.seconds() - t_panels)];
    g
}

/// An empty geometry centred on the bounding box of `points` (the origin when there are none),
/// with the box's half diagonal as its radius; also returns the centre.
fn framed<'a>(points: impl Iterator<Item = &'a DVec3>) -> (DVec3, RenderGeometry) {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in points {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    if !lo.is_finite() {
        (lo, hi) = (DVec3::ZERO, DVec3::ZERO);
    }
    let c = (lo + hi) * 0.5;
    (c, RenderGeometry { centre: c.to_array(), radius: ((hi - lo).length() * 0.5).max(1e-6), ..Default::default() })
}

/// The loaded surface alone (shown before the first solve), centred on its bounding box.
pub fn surface_only(project: &Project) -> RenderGeometry {
    let (c, mut g) = framed(project.surface_vertices().iter());
    g.fields = vec![("divergence", vec![]), ("kink", vec![]), ("deviation", vec![]), ("importance", vec![])];
    g.set_surface(project, c);
    g
}


fn set(o: &Object, k: &str, v: &JsValue) {
    Reflect::set(o, &JsValue::from_str(k), v).expect("set on a plain object");
}

impl RenderGeometry {
    /// The reference surface relative to `c`: positions, vertex normals, indices.
    fn set_surface(&mut self, project: &Project, c: DVec3) {
        let surf = project.surface_vertices();
        let n = vertex_normals(&surf, &project.surface.triangles);
        for (v, nv) in surf.iter().zip(&n) {
            push3(&mut self.surface_positions, *v - c);
            push3(&mut self.surface_normals, *nv);
        }
        self.surface_indices = project.surface.triangles.iter().flatten().copied().collect();
    }

    /// A plain JS object of typed arrays (their buffers are the transfer list).
    pub fn to_js(&self) -> Object {
        let o = Object::new();
        set(&o, "centre", &Float64Array::from(&self.centre[..]));
        set(&o, "radius", &JsValue::from_f64(self.radius));
        set(&o, "positions", &Float32Array::from(&self.positions[..]));
        set(&o, "normals", &Float32Array::from(&self.normals[..]));
        set(&o, "indices", &Uint32Array::from(&self.indices[..]));
        set(&o, "triPanel", &Uint32Array::from(&self.tri_panel[..]));
        set(&o, "seamLines", &Float32Array::from(&self.seam_lines[..]));
        set(&o, "seamSharp", &Uint8Array::from(&self.seam_sharp[..]));
        set(&o, "axisLines", &Float32Array::from(&self.axis_lines[..]));
        let f = Object::new();
        for (name, v) in &self.fields {
            set(&f, name, &Float32Array::from(&v[..]));
        }
        set(&o, "fields", &f);
        set(&o, "sampleDivergence", &Float32Array::from(&self.sample_divergence[..]));
        set(&o, "sampleKink", &Float32Array::from(&self.sample_kink[..]));
        set(&o, "surfacePositions", &Float32Array::from(&self.surface_positions[..]));
        set(&o, "surfaceNormals", &Float32Array::from(&self.surface_normals[..]));
        set(&o, "surfaceIndices", &Uint32Array::from(&self.surface_indices[..]));
        o
    }
}
