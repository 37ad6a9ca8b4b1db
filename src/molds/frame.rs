//! The local frame of a segment: PCA plane, a least-squares cubic height field over it
//! (re-centred twice so the frame is the fitted surface's tangent frame), and from it the
//! principal curvatures, principal directions and third-order coefficients that every type's
//! initial guess and the shape signature start from.
//!
//! Height field in the frame (o; d1, d2, n):
//! `z = (k1 x² + k2 y²)/2 + c30 x³ + c21 x²y + c12 xy² + c03 y³`, with |k1| ≥ |k2|
//! (SPEC's cubic convention). The 8 proper symmetries of the square frame ([`Sym`]) map these
//! coefficients among themselves; an in-plane reflection is paired with a normal flip, so every
//! variant is still a right-handed frame reachable by a rigid motion.

use glam::{DMat3, DVec3};
use crate::math as m;

use super::lm::solve_sym;
use super::{Motion, Samples};

/// A segment's local frame and height-field expansion (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LocalFrame {
    /// The fitted surface point above the weighted centroid.
    pub origin: DVec3,
    /// Principal direction of `k1` (the larger |curvature|).
    pub d1: DVec3,
    /// `n × d1`.
    pub d2: DVec3,
    /// Unit normal, oriented with the samples' reference normals.
    pub n: DVec3,
    pub k1: f64,
    pub k2: f64,
    /// `[c30, c21, c12, c03]`.
    pub c: [f64; 4],
    /// Half size L of the segment: that of the uniform square with the same variances of x² and
    /// y², `((45/8)(Var x² + Var y²))^¼`, so that ALGORITHM.md's RMS formula holds for the
    /// quadratic terms whatever the sampling (1 for a uniform 2 m × 2 m square).
    pub half_size: f64,
    /// Weighted centroid of the samples.
    pub centroid: DVec3,
    /// RMS of the samples about the fitted cubic height field.
    pub fit_rms: f64,
}

/// One of the 8 proper symmetries of a square frame: old `(x, y) = (sx X, sy Y)`, or
/// `(sx Y, sy X)` when `swap`; `z = σ Z` with `σ = det`, so the frame stays right-handed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sym {
    pub swap: bool,
    pub sx: f64,
    pub sy: f64,
}

impl Sym {
    pub const IDENTITY: Sym = Sym { swap: false, sx: 1.0, sy: 1.0 };
    /// All 8, identity first.
    pub const ALL: [Sym; 8] = [
        Sym { swap: false, sx: 1.0, sy: 1.0 },
        Sym { swap: false, sx: -1.0, sy: -1.0 },
        Sym { swap: false, sx: 1.0, sy: -1.0 },
        Sym { swap: false, sx: -1.0, sy: 1.0 },
        Sym { swap: true, sx: 1.0, sy: 1.0 },
        Sym { swap: true, sx: -1.0, sy: -1.0 },
        Sym { swap: true, sx: 1.0, sy: -1.0 },
        Sym { swap: true, sx: -1.0, sy: 1.0 },
    ];
    /// The normal's sign (determinant of the in-plane map).
    #[inline]
    pub fn sigma(self) -> f64 {
        if self.swap {
            -self.sx * self.sy
        } else {
            self.sx * self.sy
        }
    }
    /// Coefficients `[q1, q2, c30, c21, c12, c03]` of `z = q1 x² + q2 y² + cubic` (any uniform
    /// scaling of the quadratic pair, e.g. curvatures or ALGORITHM's a, b, or a scaled signature)
    /// seen in the transformed frame.
    #[inline]
    pub fn apply(self, u: &[f64; 6]) -> [f64; 6] {
        let s = self.sigma();
        let (sx, sy) = (s * self.sx, s * self.sy);
        if self.swap {
            [s * u[1], s * u[0], sy * u[5], sx * u[4], sy * u[3], sx * u[2]]
        } else {
            [s * u[0], s * u[1], sx * u[2], sy * u[3], sx * u[4], sy * u[5]]
        }
    }
}

impl LocalFrame {
    /// `[d1 d2 n]` as a rotation (frame → world).
    pub fn rotation(&self) -> DMat3 {
        DMat3::from_cols(self.d1, self.d2, self.n)
    }

    /// ALGORITHM.md's coefficients `(a, b, c, d, e, f) = (k1/2, k2/2, c30, c21, c12, c03)`.
    pub fn coeffs(&self) -> [f64; 6] {
        [0.5 * self.k1, 0.5 * self.k2, self.c[0], self.c[1], self.c[2], self.c[3]]
    }

    /// The same frame and surface, described in the symmetric frame `s`.
    pub fn apply(&self, s: Sym) -> LocalFrame {
        let u = s.apply(&[self.k1, self.k2, self.c[0], self.c[1], self.c[2], self.c[3]]);
        let (d1, d2) = if s.swap {
            (self.d2 * s.sy, self.d1 * s.sx)
        } else {
            (self.d1 * s.sx, self.d2 * s.sy)
        };
        LocalFrame { d1, d2, n: self.n * s.sigma(), k1: u[0], k2: u[1], c: [u[2], u[3], u[4], u[5]], ..*self }
    }

    /// The variant whose first axis is ±`axis` (0: d1, 1: d2) and whose normal is chosen so that
    /// `sign · k1 ≥ 0` afterwards; `flip` turns it by 180° about the normal (negates the cubic
    /// coefficients).
    pub fn orient(&self, axis: usize, sign: f64, flip: bool) -> LocalFrame {
        let k = if axis == 0 { self.k1 } else { self.k2 };
        let sig = if sign * k < 0.0 { -1.0 } else { 1.0 };
        let f = if flip { -1.0 } else { 1.0 };
        let s = if axis == 0 {
            Sym { swap: false, sx: f, sy: f * sig }
        } else {
            Sym { swap: true, sx: f, sy: -f * sig }
        };
        self.apply(s)
    }

    /// The same frame carried by the rigid motion `m` (`m.to_world` of its points).
    pub fn moved(&self, m: &Motion) -> LocalFrame {
        let r = m.rotation;
        LocalFrame { origin: m.to_world(self.origin), centroid: m.to_world(self.centroid), d1: r * self.d1, d2: r * self.d2, n: r * self.n, ..*self }
    }

    /// The motion taking the mold frame (`p0`; columns of `mold` = e1, e2, normal, a proper
    /// rotation, mold coordinates) onto this frame.
    pub fn place(&self, p0: DVec3, mold: DMat3) -> Motion {
        let r = self.rotation() * mold.transpose();
        Motion { rotation: r, translation: self.origin - r * p0 }
    }
}

/// The local frame of a segment's samples (None for fewer than 3 points, zero total weight, or
/// collinear points).
pub fn analyze(s: &Samples) -> Option<LocalFrame> {
    analyze_points(s.points, Some(s.normals), s.weights)
}

/// [`analyze`] for bare points; `normals` (if any) only orient the frame normal.
pub fn analyze_points(
    points: &[DVec3],
    normals: Option<&[DVec3]>,
    weights: Option<&[f64]>,
) -> Option<LocalFrame> {
    let w = |i: usize| weights.map_or(1.0, |w| w[i]);
    let np = points.len();
    if np < 3 {
        return None;
    }
    let (mut ws, mut c) = (0.0, DVec3::ZERO);
    for (i, p) in points.iter().enumerate() {
        ws += w(i);
        c += *p * w(i);
    }
    if !(ws > 0.0) {
        return None;
    }
    c /= ws;
    let mut cov = [[0.0; 3]; 3];
    for (i, p) in points.iter().enumerate() {
        let d = (*p - c).to_array();
        for a in 0..3 {
            for b in 0..3 {
                cov[a][b] += w(i) * d[a] * d[b];
            }
        }
    }
    let (ev, vecs) = sym_eigen3(cov);
    if !(ev[1] > 1e-24 * ev[2].max(1e-300)) || !ev[1].is_finite() {
        return None;
    }
    let mut n = vecs[0];
    if let Some(nr) = normals {
        let s: DVec3 = (0..np).map(|i| nr[i] * w(i)).sum();
        if s.dot(n) < 0.0 {
            n = -n;
        }
    }
    let mut d1 = vecs[2];
    let mut d2 = n.cross(d1);
    let mut o = c;
    let scale = ((ev[1] + ev[2]) / ws).sqrt();
    let nb = if np >= 15 { 10 } else if np >= 8 { 6 } else { 3 };
    let mut beta = [0.0; 10];
    for it in 0..3 {
        beta = height_fit(points, &w, o, d1, d2, n, scale, nb);
        if it < 2 {
            let nn = (n - d1 * beta[1] - d2 * beta[2]).normalize();
            o += n * beta[0];
            n = nn;
            d1 = (d1 - n * n.dot(d1)).normalize();
            d2 = n.cross(d1);
        }
    }
    // Principal directions of the quadratic part.
    let (p, q, s) = (2.0 * beta[3], beta[4], 2.0 * beta[5]);
    let th = 0.5 * m::atan2(2.0 * q, p - s);
    let (sn, cs) = m::sin_cos(th);
    let ka = p * cs * cs + 2.0 * q * sn * cs + s * sn * sn;
    let kb = p * sn * sn - 2.0 * q * sn * cs + s * cs * cs;
    let mut cub = cubic_sub([beta[6], beta[7], beta[8], beta[9]], [[cs, -sn], [sn, cs]]);
    let (ea, eb) = (d1 * cs + d2 * sn, d2 * cs - d1 * sn);
    let (k1, k2, d1, d2) = if kb.abs() > ka.abs() {
        cub = cubic_sub(cub, [[0.0, -1.0], [1.0, 0.0]]);
        (kb, ka, eb, -ea)
    } else {
        (ka, kb, ea, eb)
    };
    // Moments of x² and y² (for the half size) and the fit residual.
    let (mut r2, mut mx, mut my, mut mx2, mut my2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (i, pt) in points.iter().enumerate() {
        let v = *pt - o;
        let (x, y, z) = (v.dot(d1), v.dot(d2), v.dot(n));
        let h = 0.5 * (k1 * x * x + k2 * y * y)
            + cub[0] * x * x * x
            + cub[1] * x * x * y
            + cub[2] * x * y * y
            + cub[3] * y * y * y;
        r2 += w(i) * (z - h) * (z - h);
        mx += w(i) * x * x;
        my += w(i) * y * y;
        mx2 += w(i) * x * x * x * x;
        my2 += w(i) * y * y * y * y;
    }
    let var2 = (mx2 / ws - (mx / ws).powi(2)) + (my2 / ws - (my / ws).powi(2));
    Some(LocalFrame {
        origin: o,
        d1,
        d2,
        n,
        k1,
        k2,
        c: cub,
        half_size: (45.0 / 8.0 * var2.max(0.0)).sqrt().sqrt(),
        centroid: c,
        fit_rms: (r2 / ws).sqrt(),
    })
}

/// Weighted least-squares height field `z = Σ β_k x^i y^j` (basis 1, x, y, x², xy, y², x³, x²y,
/// xy², y³; the first `nb`) in the frame (o; d1, d2, n); coefficients in metres.
#[allow(clippy::too_many_arguments)]
fn height_fit(
    points: &[DVec3],
    w: &dyn Fn(usize) -> f64,
    o: DVec3,
    d1: DVec3,
    d2: DVec3,
    n: DVec3,
    scale: f64,
    nb: usize,
) -> [f64; 10] {
    let inv = 1.0 / scale;
    let mut a = [[0.0; 10]; 10];
    let mut g = [0.0; 10];
    for (i, p) in points.iter().enumerate() {
        let v = *p - o;
        let (x, y, z) = (v.dot(d1) * inv, v.dot(d2) * inv, v.dot(n));
        let phi = [1.0, x, y, x * x, x * y, y * y, x * x * x, x * x * y, x * y * y, y * y * y];
        let wi = w(i);
        for r in 0..nb {
            let wr = wi * phi[r];
            g[r] += wr * z;
            for s in r..nb {
                a[r][s] += wr * phi[s];
            }
        }
    }
    let mut beta = solve_sym(&a, &g, nb, 0.0);
    const DEG: [i32; 10] = [0, 1, 1, 2, 2, 2, 3, 3, 3, 3];
    for k in 0..10 {
        beta[k] *= inv.powi(DEG[k]);
    }
    beta
}

/// Coefficients `[c30, c21, c12, c03]` of the binary cubic `C(m00 X + m01 Y, m10 X + m11 Y)`.
pub(crate) fn cubic_sub(c: [f64; 4], m: [[f64; 2]; 2]) -> [f64; 4] {
    let f = |xx: f64, yy: f64| {
        let x = m[0][0] * xx + m[0][1] * yy;
        let y = m[1][0] * xx + m[1][1] * yy;
        c[0] * x * x * x + c[1] * x * x * y + c[2] * x * y * y + c[3] * y * y * y
    };
    let (c30, c03) = (f(1.0, 0.0), f(0.0, 1.0));
    let sum = f(1.0, 1.0) - c30 - c03; // c21 + c12
    let dif = f(1.0, -1.0) - c30 + c03; // c12 − c21
    [c30, 0.5 * (sum - dif), 0.5 * (sum + dif), c03]
}

/// Eigen-decomposition of a symmetric 3×3 matrix (cyclic Jacobi): eigenvalues ascending and
/// their unit eigenvectors.
pub(crate) fn sym_eigen3(mut a: [[f64; 3]; 3]) -> ([f64; 3], [DVec3; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..50 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        let diag = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
        if off <= 1e-18 * diag || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for k in 0..3 {
                let (akp, akq) = (a[k][p], a[k][q]);
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let (apk, aqk) = (a[p][k], a[q][k]);
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for row in v.iter_mut() {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&i, &j| a[i][i].total_cmp(&a[j][j]));
    let col = |j: usize| DVec3::new(v[0][j], v[1][j], v[2][j]).normalize();
    (
        [a[idx[0]][idx[0]], a[idx[1]][idx[1]], a[idx[2]][idx[2]]],
        [col(idx[0]), col(idx[1]), col(idx[2])],
    )
}

#[cfg(test)]
mod tests {
    use super::super::synth::{random_motion, Lcg};
    use super::*;

    #[test]
    fn eigen3_reconstructs() {
        let a = [[4.0, 1.0, -2.0], [1.0, 3.0, 0.5], [-2.0, 0.5, 1.0]];
        let (e, v) = sym_eigen3(a);
        assert!(e[0] <= e[1] && e[1] <= e[2]);
        for k in 0..3 {
            let m = DMat3::from_cols_array_2d(&a);
            assert!((m * v[k] - v[k] * e[k]).length() < 1e-12);
        }
    }

    #[test]
    fn cubic_sub_rotates_forms() {
        let c = [0.3, -0.2, 0.7, 0.1];
        let th: f64 = 0.4;
        let (s, co) = th.sin_cos();
        let r = cubic_sub(c, [[co, -s], [s, co]]);
        let back = cubic_sub(r, [[co, s], [-s, co]]);
        for k in 0..4 {
            assert!((back[k] - c[k]).abs() < 1e-14);
        }
        let ev = |c: [f64; 4], x: f64, y: f64| c[0] * x * x * x + c[1] * x * x * y + c[2] * x * y * y + c[3] * y * y * y;
        let (xx, yy) = (0.3, -1.2);
        assert!((ev(r, xx, yy) - ev(c, co * xx - s * yy, s * xx + co * yy)).abs() < 1e-14);
    }

    /// Exact cubic height field under a random rigid motion: the frame recovers it.
    #[test]
    fn recovers_curvatures_and_cubic_terms() {
        let mut rng = Lcg::new(7);
        let (k1, k2, c) = (0.4, -0.15, [0.02, -0.01, 0.03, 0.005]);
        let m = random_motion(&mut rng, 5.0);
        let mut pts = Vec::new();
        let mut nrm = Vec::new();
        for i in 0..8 {
            for j in 0..8 {
                let (x, y) = (-1.0 + 2.0 * i as f64 / 7.0, -1.0 + 2.0 * j as f64 / 7.0);
                let z = 0.5 * (k1 * x * x + k2 * y * y) + c[0] * x * x * x + c[1] * x * x * y + c[2] * x * y * y + c[3] * y * y * y;
                pts.push(m.to_world(DVec3::new(x, y, z)));
                nrm.push(m.normal_to_world(DVec3::Z));
            }
        }
        let f = analyze(&Samples::new(&pts, &nrm)).unwrap();
        assert!(f.n.dot(m.normal_to_world(DVec3::Z)) > 0.99);
        assert!((f.k1 - k1).abs() < 1e-3 && (f.k2 - k2).abs() < 1e-3, "{f:?}");
        assert!(f.d1.dot(m.normal_to_world(DVec3::X)).abs() > 0.999);
        // An 8×8 grid with its edges on ±1: Var x² = 0.3236 − 0.4286² = 0.1399, L ≈ 1.120.
        assert!((f.half_size - 1.120).abs() < 0.005, "{}", f.half_size);
        // Every symmetric variant describes the same surface.
        for s in Sym::ALL {
            let g = f.apply(s);
            assert!((g.d1.cross(g.d2) - g.n).length() < 1e-12);
            let (x, y) = (0.3, -0.6);
            let pg = g.origin + g.d1 * x + g.d2 * y;
            let v = pg - f.origin;
            let (fx, fy) = (v.dot(f.d1), v.dot(f.d2));
            let hf = |f: &LocalFrame, x: f64, y: f64| 0.5 * (f.k1 * x * x + f.k2 * y * y) + f.c[0] * x * x * x + f.c[1] * x * x * y + f.c[2] * x * y * y + f.c[3] * y * y * y;
            let wf = f.origin + f.d1 * fx + f.d2 * fy + f.n * hf(&f, fx, fy);
            let wg = pg + g.n * hf(&g, x, y);
            assert!((wf - wg).length() < 1e-12);
        }
    }
}
