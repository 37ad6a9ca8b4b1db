//! Baselines the solver must beat: `local` (each segment the cheapest type whose own local fit
//! is acceptable, each non-plane panel its own mold: the seed's Fig. 9a) and k-means clustering
//! of cylinder radii or curvatures into K molds (the seed's Fig. 7 b, c). `custom` is
//! [`Paneling::all_custom`].

use crate::molds::{register, MoldType, Motion, Shape};
use crate::problem::Problem;
use crate::solution::{Mold, Panel, Paneling};

use super::candidates::samples;
use super::depot::Prepared;

/// The local-fitting baseline.
pub fn local(problem: &Problem, prep: &Prepared) -> Paneling {
    let mut molds = vec![Mold { shape: Shape::new(MoldType::Plane, &[]) }];
    let mut panels = Vec::new();
    for (f, sf) in prep.fits.iter().enumerate() {
        // The cheapest acceptable type; between equal prices, the closer fit.
        let mut best: Option<(f64, usize)> = None;
        let rms = |ti: usize| sf.fits[ti].as_ref().map(|x| x.rms).unwrap_or(f64::INFINITY);
        for (ti, t) in prep.types.iter().enumerate() {
            if sf.bad[ti] > 1.0 {
                continue;
            }
            let c = problem.costs.panel(t.name()) + if *t == MoldType::Plane { 0.0 } else { problem.costs.mold(t.name()) };
            if best.is_none_or(|b| c < b.0 - 1e-12 || (c <= b.0 + 1e-12 && rms(ti) < rms(b.1))) {
                best = Some((c, ti));
            }
        }
        let custom = problem.costs.own_mold("custom");
        match best {
            Some((c, ti)) if c < custom => {
                let fit = sf.fits[ti].as_ref().expect("acceptable fit exists");
                let mold = if prep.types[ti] == MoldType::Plane {
                    0
                } else {
                    molds.push(Mold { shape: fit.shape.clone() });
                    molds.len() - 1
                };
                panels.push(Panel { segment: f, mold, motion: fit.motion });
            }
            _ => {
                molds.push(Mold::custom());
                panels.push(Panel { segment: f, mold: molds.len() - 1, motion: Motion::identity() });
            }
        }
    }
    let mut p = Paneling { molds, panels, offsets: problem.edges.iter().map(|e| vec![0.0; e.curve_points.len()]).collect(), curve_points: None };
    p.compact();
    p
}

/// What k-means clusters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KMeansOn {
    Radius,
    Curvature,
}

/// Deterministic 1-D k-means (initial centres at quantiles, Lloyd iterations).
pub fn kmeans_1d(values: &[f64], k: usize) -> (Vec<f64>, Vec<usize>) {
    let mut sorted: Vec<f64> = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let k = k.max(1).min(values.len().max(1));
    let mut centres: Vec<f64> = (0..k).map(|i| sorted[((2 * i + 1) * sorted.len()) / (2 * k)]).collect();
    let mut label = vec![0usize; values.len()];
    for _ in 0..100 {
        for (i, &v) in values.iter().enumerate() {
            label[i] = (0..k).min_by(|&a, &b| (v - centres[a]).abs().total_cmp(&(v - centres[b]).abs())).unwrap_or(0);
        }
        let mut next = centres.clone();
        for (c, nc) in next.iter_mut().enumerate() {
            let (s, n) = values.iter().zip(&label).filter(|(_, &l)| l == c).fold((0.0, 0usize), |(s, n), (v, _)| (s + v, n + 1));
            if n > 0 {
                *nc = s / n as f64;
            }
        }
        if next == centres {
            break;
        }
        centres = next;
    }
    (centres, label)
}

/// K cylinder molds from k-means on the local cylinder fits; each panel registered to the
/// mold of its cluster. Segments without a cylinder fit are custom. No upgrade: the baseline
/// reports the quality it reaches.
pub fn kmeans(problem: &Problem, prep: &Prepared, k: usize, on: KMeansOn) -> Paneling {
    let ti = prep.types.iter().position(|t| *t == MoldType::Cylinder);
    let n = prep.fits.len();
    let radii: Vec<Option<f64>> = (0..n).map(|f| ti.and_then(|ti| prep.fits[f].fits[ti].as_ref()).map(|x| x.shape.params[0])).collect();
    let idx: Vec<usize> = (0..n).filter(|&f| radii[f].is_some()).collect();
    let vals: Vec<f64> = idx.iter().map(|&f| {
        let r = radii[f].expect("filtered");
        match on {
            KMeansOn::Radius => r,
            KMeansOn::Curvature => 1.0 / r,
        }
    }).collect();
    let mut molds = Vec::new();
    let mut panels: Vec<Option<Panel>> = vec![None; n];
    if !vals.is_empty() {
        let (centres, label) = kmeans_1d(&vals, k);
        for c in &centres {
            let r = match on {
                KMeansOn::Radius => *c,
                KMeansOn::Curvature => 1.0 / c,
            };
            molds.push(Mold { shape: Shape::new(MoldType::Cylinder, &[r]) });
        }
        for (j, &f) in idx.iter().enumerate() {
            let shape = &molds[label[j]].shape;
            let s = samples(problem, f);
            let own = ti.and_then(|ti| prep.fits[f].fits[ti].as_ref()).expect("clustered segments have a cylinder fit");
            let init = resized_start(&own.motion, own.shape.params[0], shape.params[0], s.points);
            if let Some(r) = register(shape, &s, Some(&init)) {
                panels[f] = Some(Panel { segment: f, mold: label[j], motion: r.motion });
            }
        }
    }
    let panels = panels
        .into_iter()
        .enumerate()
        .map(|(f, p)| {
            p.unwrap_or_else(|| {
                molds.push(Mold::custom());
                Panel { segment: f, mold: molds.len() - 1, motion: Motion::identity() }
            })
        })
        .collect();
    let mut p = Paneling { molds, panels, offsets: problem.edges.iter().map(|e| vec![0.0; e.curve_points.len()]).collect(), curve_points: None };
    p.compact();
    p
}

/// A start for placing a segment on a cylinder of radius `to` from its own fit (radius
/// `from`, `motion`): the own motion shifted along the mold's radial direction through the
/// panel's centre, so the panel keeps its place and only the curvature differs. The own motion
/// alone leaves the radius difference as an offset (on `facade`, k-means' near-flat cluster
/// mold of a huge radius put panels kilometres away, beyond the registration's reach).
fn resized_start(motion: &Motion, from: f64, to: f64, points: &[glam::DVec3]) -> Motion {
    let inv = motion.inverse();
    let centre = points.iter().map(|&p| inv.to_world(p)).sum::<glam::DVec3>() / points.len().max(1) as f64;
    let radial = glam::DVec3::new(centre.x, 0.0, centre.z).normalize_or_zero();
    Motion { rotation: motion.rotation, translation: motion.translation + motion.rotation * ((from - to) * radial) }
}

#[cfg(test)]
mod tests {
    #[test]
    fn kmeans_separates_clusters() {
        let v = [1.0, 1.1, 0.9, 5.0, 5.2, 9.0];
        let (c, l) = super::kmeans_1d(&v, 3);
        assert_eq!(l[0], l[1]);
        assert_ne!(l[0], l[3]);
        assert_ne!(l[3], l[5]);
        assert!((c[l[0]] - 1.0).abs() < 1e-12);
    }
}
