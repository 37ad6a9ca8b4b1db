//! The problem: a validated project turned into geometry the solver works on — surface with
//! BVH, layout with adjacency, thresholds in model units, seam curve points and segment samples.

use glam::DVec3;

use crate::cost::CostTable;
use crate::geom::sampling::{edge_curve_points, normal_on_side_within, Fan};
use crate::geom::{Layout, Surface};
use crate::io::error::{Error, ErrorKind, InputError};
use crate::io::project::{ImportanceJson, Project, Thresholds};

/// Most seam samples per seam.
pub const MAX_SEAM_SAMPLES: usize = 64;
/// Interior samples per segment used for fitting and deviation.
pub const INTERIOR_TARGET: usize = 48;
/// Caps on input size (the importers cap raw elements; these cap what the solver accepts).
pub const MAX_TRIANGLES: usize = 5_000_000;
pub const MAX_SEGMENTS: usize = 50_000;

/// Samples of one segment on F: interior points first, then the points of its edges.
#[derive(Debug, Clone)]
pub struct SegmentSamples {
    pub points: Vec<DVec3>,
    pub normals: Vec<DVec3>,
    pub interior: usize,
    /// Distance of each interior point to F's triangles (the interior points are lifted onto
    /// the smooth surface): with it, `|p − q| + off_f[j]` bounds a panel point's deviation
    /// without a search of F.
    pub off_f: Vec<f64>,
    pub fan: Fan,
    pub fan_resolution: usize,
    /// F's normal at the fan centre (orients panel normals to the front side).
    pub centre_normal: DVec3,
}

/// A solved-for seam sample site.
#[derive(Debug, Clone)]
pub struct SeamSite {
    pub edge: usize,
    /// Curve points on F (before displacement) and F's normal there.
    pub curve_points: Vec<DVec3>,
    pub normals: Vec<DVec3>,
    /// F's closest point to each curve point (the curve point lies on F up to the facets' sag)
    /// and its distance (the sag).
    pub feet: Vec<DVec3>,
    pub sags: Vec<f64>,
    /// Per segment of the edge (in the order of the layout edge's `faces`), F's normal seen
    /// from that segment (`normal_on_side` toward its centre) at each curve point, and on a
    /// smooth seam at each foot (empty elsewhere): the normals the acceptance sites compare
    /// molds and custom panels with (`solve::accept::site_geometry`), made once per problem.
    pub side_normals: Vec<Vec<DVec3>>,
    pub foot_normals: Vec<Vec<DVec3>>,
}

pub struct Problem {
    pub units: String,
    /// Metres per model unit.
    pub metres_per_unit: f64,
    pub surface: Surface,
    pub layout: Layout,
    pub thresholds: Thresholds,
    pub sharp_auto_deg: Option<f64>,
    pub costs: CostTable,
    pub types: Vec<String>,
    pub seam_samples: usize,
    pub seed: u64,
    /// Per edge (seams and boundary edges), its curve points (seam sites) in edge direction.
    pub edges: Vec<SeamSite>,
    pub segments: Vec<SegmentSamples>,
    /// Kink limit per seam sample (degrees), when the project has importance; indexed like `edges`.
    pub kink_limits: Option<Vec<Vec<f64>>>,
    /// Importance per seam sample in [0, 1], when the project has importance.
    pub importance: Option<Vec<Vec<f64>>>,
    /// Divergence limit per seam sample (mm), when the importance settings make it adaptive.
    pub divergence_limits: Option<Vec<Vec<f64>>>,
    /// Deviation margin per seam sample (mm), when the importance settings make it adaptive.
    pub deviation_limits: Option<Vec<Vec<f64>>>,
    /// Deviation margin per segment interior (mm): the tightest of its edges' samples.
    pub segment_deviation_limits: Option<Vec<f64>>,
}

fn units_to_metres(u: &str) -> Option<f64> {
    match u {
        "m" => Some(1.0),
        "cm" => Some(0.01),
        "mm" => Some(0.001),
        _ => None,
    }
}

fn check_threshold(name: &str, v: f64) -> Result<(), Error> {
    if !v.is_finite() || v <= 0.0 {
        return Err(InputError::element("project", format!("thresholds.{name}"), ErrorKind::OutOfRange,
            format!("{v} must be a positive number")).into());
    }
    Ok(())
}

/// The (min, max) of an adaptive limit, or None when neither end is given; a missing end is
/// the global threshold. Both ends positive, min ≤ max.
fn adaptive_range(name: &str, min: Option<f64>, max: Option<f64>, global: f64) -> Result<Option<(f64, f64)>, Error> {
    if min.is_none() && max.is_none() {
        return Ok(None);
    }
    let (lo, hi) = (min.unwrap_or(global), max.unwrap_or(global));
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
        return Err(InputError::element("project", format!("importance.{name}_min_mm"), ErrorKind::OutOfRange,
            format!("{name}_min_mm {lo} and {name}_max_mm {hi} must be positive with min ≤ max (a missing one is the global threshold)")).into());
    }
    Ok(Some((lo, hi)))
}

impl Problem {
    /// Model units per millimetre.
    pub fn mm(&self) -> f64 {
        0.001 / self.metres_per_unit
    }
    pub fn divergence_tol(&self) -> f64 {
        self.thresholds.divergence_mm * self.mm()
    }
    pub fn deviation_tol(&self) -> f64 {
        self.thresholds.deviation_mm * self.mm()
    }

    /// Validates a project and builds the problem.
    pub fn from_project(p: &Project) -> Result<Problem, Error> {
        Self::build(p, true)
    }

    /// [`Problem::from_project`] for a layout that a rationalisation moved (`crate::rational`):
    /// its vertices may lie farther from F than the deviation margin — the report measures
    /// and flags that — so they are not rejected as a user's layout would be.
    pub fn from_moved_layout(p: &Project) -> Result<Problem, Error> {
        Self::build(p, false)
    }

    fn build(p: &Project, vertices_near_f: bool) -> Result<Problem, Error> {
        let metres_per_unit = units_to_metres(&p.units).ok_or_else(|| {
            InputError::element("project", "units", ErrorKind::OutOfRange, format!("unknown units {:?} (use m, cm or mm)", p.units))
        })?;
        let t = p.thresholds;
        check_threshold("kink_deg", t.kink_deg)?;
        check_threshold("divergence_mm", t.divergence_mm)?;
        check_threshold("deviation_mm", t.deviation_mm)?;
        if !(2..=MAX_SEAM_SAMPLES).contains(&p.seam_samples) {
            return Err(InputError::element("project", "seam_samples", ErrorKind::OutOfRange,
                format!("{} must be between 2 and {MAX_SEAM_SAMPLES}", p.seam_samples)).into());
        }
        if let Some(a) = p.sharp_auto_deg {
            if !a.is_finite() || a <= 0.0 || a >= 180.0 {
                return Err(InputError::element("project", "sharp_auto_deg", ErrorKind::OutOfRange, format!("{a} must be between 0 and 180 degrees")).into());
            }
        }
        let costs = CostTable::resolve(&p.costs).map_err(|m| InputError::element("project", "costs", ErrorKind::OutOfRange, m))?;
        for ty in &p.types {
            if !crate::cost::TYPE_NAMES.contains(&ty.as_str()) || ty == "custom" {
                return Err(InputError::element("project", "types", ErrorKind::OutOfRange,
                    format!("unknown mold type {ty:?} (plane, cylinder, cone, paraboloid, torus, cubic)")).into());
            }
        }
        if p.surface.triangles.len() > MAX_TRIANGLES {
            return Err(InputError::file("surface", ErrorKind::TooLarge,
                format!("{} triangles is over the limit of {MAX_TRIANGLES}", p.surface.triangles.len())).into());
        }
        if p.layout.faces.len() > MAX_SEGMENTS {
            return Err(InputError::file("layout", ErrorKind::TooLarge,
                format!("{} segments is over the limit of {MAX_SEGMENTS}", p.layout.faces.len())).into());
        }
        let surface = Surface::new("surface", p.surface_vertices(), p.surface.triangles.clone())?;
        let mut layout = Layout::new("layout", p.layout_vertices(), p.layout.faces.clone(), &p.layout.sharp_edges)?;
        let mm = 0.001 / metres_per_unit;
        // The loosest deviation margin anywhere (adaptive margins are at most their max).
        let loosest_dev = p.importance.as_ref().and_then(|i| i.deviation_max_mm).unwrap_or(t.deviation_mm);
        let margin = loosest_dev * mm;
        // Every layout vertex used by a face must lie within the deviation margin of F.
        let mut used = vec![false; layout.vertices.len()];
        for f in &layout.faces {
            for &i in f {
                used[i as usize] = true;
            }
        }
        for (i, &v) in layout.vertices.iter().enumerate() {
            if !used[i] || !vertices_near_f {
                continue;
            }
            let d = surface.distance(v);
            if d > margin {
                return Err(InputError::element("layout", format!("vertex {i}"), ErrorKind::FarFromSurface,
                    format!("lies {:.1} mm from the surface, farther than the deviation margin of {} mm", d / mm, loosest_dev)).into());
            }
        }
        let n = p.seam_samples;
        // Edges and segments are sampled in parallel (`par`, in item order).
        let edges: Vec<SeamSite> = crate::par::map_range(0..layout.edges.len(), |e| {
            let [a, b] = layout.edges[e].vertices.map(|i| layout.vertices[i as usize]);
            let lifted = edge_curve_points(&surface, a, b, n);
            let hits: Vec<_> = lifted.iter().map(|&(c, bound)| surface.closest_below(c, bound)).collect();
            let curve_points: Vec<DVec3> = lifted.into_iter().map(|(c, _)| c).collect();
            SeamSite {
                edge: e,
                normals: hits.iter().map(|h| h.normal).collect(),
                feet: hits.iter().map(|h| h.point).collect(),
                sags: hits.iter().map(|h| h.distance).collect(),
                curve_points,
                side_normals: Vec::new(),
                foot_normals: Vec::new(),
            }
        });
        if let Some(a) = p.sharp_auto_deg {
            let cps: Vec<Vec<DVec3>> = edges.iter().map(|e| e.curve_points.clone()).collect();
            crate::quality::sharp::detect(&surface, &mut layout, &cps, a, metres_per_unit);
        }
        let layout = layout;
        // Per segment its samples, and per edge of it F's normals seen from it (see `SeamSite`).
        let sampled = crate::par::map_range(0..layout.faces.len(), |f| {
                let fan = Fan::new(&surface, &layout, f);
                let m = fan.resolution_for(INTERIOR_TARGET);
                // Each search starts from a bound: a lifted point's offset from its foot, a
                // nudged point's nudge plus its own distance (the same hits, found faster).
                let lifted: Vec<(DVec3, f64)> = fan.interior_chord_points(m).into_iter().map(|x| surface.smooth_point(x)).collect();
                let hits: Vec<_> = lifted.iter().map(|&(x, bound)| surface.closest_below(x, bound)).collect();
                let mut points: Vec<DVec3> = lifted.into_iter().map(|(x, _)| x).collect();
                let interior = points.len();
                let off_f: Vec<f64> = hits.iter().map(|h| h.distance).collect();
                let mut normals: Vec<DVec3> = hits.iter().map(|h| h.normal).collect();
                let mut sides = Vec::with_capacity(layout.face_edges[f].len());
                for &e in &layout.face_edges[f] {
                    let (site, edge) = (&edges[e as usize], &layout.edges[e as usize]);
                    let seen = |(q, dist): (&DVec3, f64)| normal_on_side_within(&surface, *q, fan.centre, dist);
                    let at_curve: Vec<DVec3> = site.curve_points.iter().zip(site.sags.iter().copied()).map(seen).collect();
                    let at_feet: Vec<DVec3> = if edge.is_seam() && edge.sharp.is_none() { site.feet.iter().map(|q| seen((q, 0.0))).collect() } else { Vec::new() };
                    // skip the last sample: it is the next edge's first
                    let k = site.curve_points.len() - 1;
                    points.extend_from_slice(&site.curve_points[..k]);
                    normals.extend_from_slice(&at_curve[..k]);
                    sides.push((e as usize, at_curve, at_feet));
                }
                let centre_normal = surface.closest_below(fan.centre, 0.0).normal;
                (SegmentSamples { points, normals, interior, off_f, fan, fan_resolution: m, centre_normal }, sides)
            });
        let mut edges = edges;
        for (e, site) in edges.iter_mut().enumerate() {
            let slots = layout.edges[e].faces.len();
            (site.side_normals, site.foot_normals) = (vec![Vec::new(); slots], vec![Vec::new(); slots]);
        }
        let mut segments = Vec::with_capacity(sampled.len());
        for (f, (samples, sides)) in sampled.into_iter().enumerate() {
            for (e, at_curve, at_feet) in sides {
                if let Some(slot) = layout.edges[e].faces.iter().position(|&g| g as usize == f) {
                    (edges[e].side_normals[slot], edges[e].foot_normals[slot]) = (at_curve, at_feet);
                }
            }
            segments.push(samples);
        }
        Ok(Problem {
            units: p.units.clone(),
            metres_per_unit,
            surface,
            layout,
            thresholds: t,
            sharp_auto_deg: p.sharp_auto_deg,
            costs,
            types: p.types.clone(),
            seam_samples: n,
            seed: p.seed,
            edges,
            segments,
            kink_limits: None,
            importance: None,
            divergence_limits: None,
            deviation_limits: None,
            segment_deviation_limits: None,
        })
        .and_then(|mut pr| {
            pr.set_importance(p)?;
            Ok(pr)
        })
    }

    /// Computes importance and per-sample kink limits from the project's `importance` settings.
    fn set_importance(&mut self, p: &Project) -> Result<(), Error> {
        use crate::quality::importance::{adaptive_limit, eye_points, kink_limit, visibility};
        let Some(imp) = &p.importance else {
            if let Some(v) = &p.importance_values {
                let imp = crate::io::project::ImportanceJson { importance_values: Some(v.clone()), ..Default::default() };
                return self.set_importance(&Project { importance: Some(ImportanceJson { kink_min_deg: 1.0, kink_max_deg: 6.0, ..imp }), ..p.clone() });
            }
            return Ok(());
        };
        let (kmin, kmax) = (imp.kink_min_deg, imp.kink_max_deg);
        if !(kmin.is_finite() && kmax.is_finite() && kmin > 0.0 && kmin <= kmax) {
            return Err(InputError::element("project", "importance", ErrorKind::OutOfRange,
                format!("kink_min_deg {kmin} and kink_max_deg {kmax} must be positive with min ≤ max")).into());
        }
        let values: Vec<Vec<f64>> = if let Some(v) = &imp.importance_values {
            if v.len() != self.layout.vertices.len() {
                return Err(InputError::element("project", "importance_values", ErrorKind::OutOfRange,
                    format!("has {} values, the layout has {} vertices", v.len(), self.layout.vertices.len())).into());
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite() || *x < 0.0 || *x > 1.0) {
                return Err(InputError::element("project", format!("importance_values[{i}]"), ErrorKind::OutOfRange,
                    format!("{} must be between 0 and 1", v[i])).into());
            }
            self.layout.edges.iter().zip(&self.edges).map(|(edge, site)| {
                let (a, b) = (v[edge.vertices[0] as usize], v[edge.vertices[1] as usize]);
                let n = site.curve_points.len();
                (0..n).map(|k| a + (b - a) * k as f64 / (n - 1).max(1) as f64).collect()
            }).collect()
        } else {
            let mut occluders = Vec::new();
            for (i, o) in imp.occluders.iter().enumerate() {
                let verts = o.vertices.iter().map(|v| DVec3::from_array(*v)).collect();
                occluders.push(Surface::new(&format!("occluder {i}"), verts, o.triangles.clone())?);
            }
            for (i, path) in imp.paths.iter().enumerate() {
                if let Some(k) = path.iter().position(|q| !q.iter().all(|x| x.is_finite())) {
                    return Err(InputError::element("project", format!("importance.paths[{i}][{k}]"), ErrorKind::NonFinite, "coordinate is NaN or infinite").into());
                }
            }
            let eyes = eye_points(&imp.paths, imp.eye_height);
            let (lo, hi) = self.surface.bounds();
            let scale = (hi - lo).length().max(1e-9);
            let surface = &self.surface;
            // F's normal seen from the edge's first segment (`SeamSite::side_normals`).
            self.edges.iter().map(|site| {
                site.curve_points.iter().zip(&site.side_normals[0]).map(|(&c, &n)| visibility(surface, &occluders, &eyes, c, n, scale)).collect()
            }).collect()
        };
        self.kink_limits = Some(values.iter().map(|v| v.iter().map(|&i| kink_limit(i, kmin, kmax)).collect()).collect());
        let per_sample = |(lo, hi): (f64, f64)| -> Vec<Vec<f64>> { values.iter().map(|v| v.iter().map(|&i| adaptive_limit(i, lo, hi)).collect()).collect() };
        let t = self.thresholds;
        if let Some(range) = adaptive_range("divergence", imp.divergence_min_mm, imp.divergence_max_mm, t.divergence_mm)? {
            self.divergence_limits = Some(per_sample(range));
        }
        if let Some(range) = adaptive_range("deviation", imp.deviation_min_mm, imp.deviation_max_mm, t.deviation_mm)? {
            let limits = per_sample(range);
            self.segment_deviation_limits = Some(self.layout.face_edges.iter().map(|edges| {
                edges.iter().flat_map(|&e| limits[e as usize].iter().copied()).fold(f64::INFINITY, f64::min)
            }).collect());
            self.deviation_limits = Some(limits);
        }
        self.importance = Some(values);
        Ok(())
    }

    /// The divergence limit (model units) at sample `k` of edge `e`.
    pub fn divergence_limit(&self, e: usize, k: usize) -> f64 {
        self.divergence_limit_mm(e, k) * self.mm()
    }
    /// The divergence limit (mm) at sample `k` of edge `e`.
    pub fn divergence_limit_mm(&self, e: usize, k: usize) -> f64 {
        match &self.divergence_limits {
            Some(l) => l[e][k],
            None => self.thresholds.divergence_mm,
        }
    }
    /// The deviation margin (model units) at sample `k` of edge `e`.
    pub fn deviation_limit(&self, e: usize, k: usize) -> f64 {
        self.deviation_limit_mm(e, k) * self.mm()
    }
    /// The deviation margin (mm) at sample `k` of edge `e`.
    pub fn deviation_limit_mm(&self, e: usize, k: usize) -> f64 {
        match &self.deviation_limits {
            Some(l) => l[e][k],
            None => self.thresholds.deviation_mm,
        }
    }
    /// The deviation margin (model units) inside segment `f`.
    pub fn segment_deviation_limit(&self, f: usize) -> f64 {
        self.segment_deviation_limit_mm(f) * self.mm()
    }
    /// The deviation margin (mm) inside segment `f`.
    pub fn segment_deviation_limit_mm(&self, f: usize) -> f64 {
        match &self.segment_deviation_limits {
            Some(l) => l[f],
            None => self.thresholds.deviation_mm,
        }
    }
    /// The loosest divergence limit anywhere (model units).
    pub fn loosest_divergence(&self) -> f64 {
        match &self.divergence_limits {
            Some(l) => l.iter().flatten().copied().fold(0.0, f64::max) * self.mm(),
            None => self.divergence_tol(),
        }
    }
    /// The loosest deviation margin anywhere (model units).
    pub fn loosest_deviation(&self) -> f64 {
        match &self.deviation_limits {
            Some(l) => l.iter().flatten().copied().fold(0.0, f64::max) * self.mm(),
            None => self.deviation_tol(),
        }
    }

    /// Moves the global kink threshold (a kink slider): nothing else a problem holds depends
    /// on it (the per-sample limits of an importance come from its own kink range), so this
    /// equals [`Problem::from_project`] at `kink_deg` without sampling F again.
    pub fn set_kink_deg(&mut self, kink_deg: f64) -> Result<(), Error> {
        check_threshold("kink_deg", kink_deg)?;
        self.thresholds.kink_deg = kink_deg;
        Ok(())
    }

    /// The kink limit (degrees) at sample `k` of edge `e`.
    pub fn kink_limit(&self, e: usize, k: usize) -> f64 {
        match &self.kink_limits {
            Some(l) => l[e][k],
            None => self.thresholds.kink_deg,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A kink move on a built problem equals building the problem at the new kink, with and
    /// without importance.
    #[test]
    fn set_kink_deg_equals_a_new_problem() {
        let plain = crate::datasets::generate("facade").expect("facade dataset").to_project();
        let n = plain.layout.vertices.len();
        let ramp = Project { importance_values: Some((0..n).map(|i| i as f64 / n as f64).collect()), ..plain.clone() };
        for mut p in [plain, ramp] {
            let mut moved = Problem::from_project(&p).unwrap();
            moved.set_kink_deg(2.5).unwrap();
            p.thresholds.kink_deg = 2.5;
            let fresh = Problem::from_project(&p).unwrap();
            assert_eq!(moved.thresholds.kink_deg, fresh.thresholds.kink_deg);
            for e in 0..fresh.edges.len() {
                assert_eq!(moved.edges[e].curve_points, fresh.edges[e].curve_points);
                for k in 0..fresh.edges[e].curve_points.len() {
                    assert_eq!(moved.kink_limit(e, k), fresh.kink_limit(e, k));
                }
            }
            for (a, b) in moved.segments.iter().zip(&fresh.segments) {
                assert_eq!((&a.points, &a.normals), (&b.points, &b.normals));
            }
            assert_eq!(moved.kink_limits.is_some(), p.importance_values.is_some());
            assert!(moved.set_kink_deg(f64::NAN).is_err() && moved.set_kink_deg(0.0).is_err());
        }
    }
}
