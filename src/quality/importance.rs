//! Importance (adaptive quality, the seed's section 4.2): the visibility of each seam sample
//! from access paths — the share of eye points that see it, front-facing and unoccluded by F
//! or the occluder meshes — or explicit per-layout-vertex values interpolated along the seams.
//! The kink limit at a point is `kink_max − importance · (kink_max − kink_min)`; the optional
//! adaptive divergence and deviation margins interpolate the same way.

use glam::DVec3;

use crate::geom::Surface;

/// Relative offset of ray origins from the surface, so a ray does not hit its own start.
const EPS: f64 = 1e-6;

/// Visibility of `p` (with front normal `n`) from eye points: share in [0, 1].
pub fn visibility(surface: &Surface, occluders: &[Surface], eyes: &[DVec3], p: DVec3, n: DVec3, scale: f64) -> f64 {
    if eyes.is_empty() {
        return 0.0;
    }
    let origin = p + n * (EPS * scale);
    let mut seen = 0usize;
    // The triangle that blocked the last sight line, per mesh (F first, then the occluders).
    let mut cache = vec![u32::MAX; 1 + occluders.len()];
    for &e in eyes {
        let d = e - origin;
        if d.dot(n) <= 0.0 {
            continue; // back-facing
        }
        // Ray from the point toward the eye: blocked if anything lies in between.
        let max_s = 1.0 - 1e-9;
        if surface.segment_blocked(origin, d, max_s, &mut cache[0]) {
            continue;
        }
        if occluders.iter().zip(&mut cache[1..]).any(|(o, c)| o.segment_blocked(origin, d, max_s, c)) {
            continue;
        }
        seen += 1;
    }
    seen as f64 / eyes.len() as f64
}

/// Visibility of many points at once: `points` holds (point, front normal) pairs.
pub fn visibility_all(surface: &Surface, occluders: &[Surface], eyes: &[DVec3], points: &[(DVec3, DVec3)], scale: f64) -> Vec<f64> {
    points.iter().map(|&(p, n)| visibility(surface, occluders, eyes, p, n, scale)).collect()
}

/// Eye points: the path points raised by `eye_height` along +z.
pub fn eye_points(paths: &[Vec<[f64; 3]>], eye_height: f64) -> Vec<DVec3> {
    paths.iter().flatten().map(|p| DVec3::from_array(*p) + DVec3::Z * eye_height).collect()
}

/// The kink limit for an importance value.
pub fn kink_limit(importance: f64, kink_min: f64, kink_max: f64) -> f64 {
    adaptive_limit(importance, kink_min, kink_max)
}

/// Any adaptive limit (kink, divergence, deviation): `min` at importance 1, `max` at 0, linear
/// in between.
pub fn adaptive_limit(importance: f64, min: f64, max: f64) -> f64 {
    max - importance.clamp(0.0, 1.0) * (max - min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(z: f64, x0: f64, x1: f64) -> Surface {
        let v = vec![DVec3::new(x0, -10.0, z), DVec3::new(x1, -10.0, z), DVec3::new(x1, 10.0, z), DVec3::new(x0, 10.0, z)];
        Surface::new("q", v, vec![[0, 1, 2], [0, 2, 3]]).unwrap()
    }

    #[test]
    fn occluder_lowers_visibility_and_backfaces_are_unseen() {
        let f = quad(0.0, -10.0, 10.0);
        let eyes: Vec<DVec3> = (0..10).map(|i| DVec3::new(-5.0 + i as f64, 0.0, 5.0)).collect();
        let p = DVec3::new(0.0, 0.0, 0.0);
        assert_eq!(visibility(&f, &[], &eyes, p, DVec3::Z, 10.0), 1.0);
        assert_eq!(visibility(&f, &[], &eyes, p, -DVec3::Z, 10.0), 0.0);
        // A roof over half of the eyes' sight lines.
        let roof = quad(2.0, -10.0, 0.0);
        let v = visibility(&f, &[roof], &eyes, p, DVec3::Z, 10.0);
        assert!(v > 0.3 && v < 0.7, "visibility {v}");
        assert_eq!(kink_limit(1.0, 1.0, 6.0), 1.0);
        assert_eq!(kink_limit(0.0, 1.0, 6.0), 6.0);
    }
}
