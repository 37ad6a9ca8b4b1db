//! Deterministic synthetic data for tests and benchmarks: a small LCG, random rigid motions, and
//! sample patches of exact (optionally noisy) placed mold surfaces or any other surface given by
//! its closest-point map.

use glam::{DMat3, DQuat, DVec3};

use super::{MoldType, Motion, Samples, Shape};

/// Knuth's 64-bit LCG; plenty for test data and reproducible everywhere.
#[derive(Clone, Debug)]
pub struct Lcg(u64);

impl Lcg {
    pub fn new(seed: u64) -> Self {
        let mut l = Lcg(seed ^ 0x9E37_79B9_7F4A_7C15);
        l.next_u64();
        l
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        self.0
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// ±1 with equal odds.
    pub fn sign(&mut self) -> f64 {
        if self.uniform() < 0.5 {
            -1.0
        } else {
            1.0
        }
    }
    /// Approximately standard normal (sum of four uniforms, scaled to unit variance).
    pub fn gauss(&mut self) -> f64 {
        let s: f64 = (0..4).map(|_| self.uniform()).sum();
        (s - 2.0) * 3f64.sqrt()
    }
    /// Uniform on the unit sphere.
    pub fn unit_vector(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            let l = v.length();
            if l > 1e-3 && l <= 1.0 {
                return v / l;
            }
        }
    }
}

/// A uniformly random rotation.
pub fn random_rotation(rng: &mut Lcg) -> DMat3 {
    loop {
        let q = DQuat::from_xyzw(rng.gauss(), rng.gauss(), rng.gauss(), rng.gauss());
        if q.length() > 1e-3 {
            return DMat3::from_quat(q.normalize());
        }
    }
}

/// A random rotation and a translation with coordinates in [−extent, extent].
pub fn random_motion(rng: &mut Lcg, extent: f64) -> Motion {
    let r = random_rotation(rng);
    let t = DVec3::new(rng.range(-extent, extent), rng.range(-extent, extent), rng.range(-extent, extent));
    Motion { rotation: r, translation: t }
}

/// World-space sample points and unit normals (oriented consistently).
#[derive(Clone, Debug, Default)]
pub struct Patch {
    pub points: Vec<DVec3>,
    pub normals: Vec<DVec3>,
}

impl Patch {
    pub fn samples(&self) -> Samples<'_> {
        Samples::new(&self.points, &self.normals)
    }
    /// The same patch moved by `m`.
    pub fn moved(&self, m: &Motion) -> Patch {
        Patch {
            points: self.points.iter().map(|&p| m.to_world(p)).collect(),
            normals: self.normals.iter().map(|&n| m.normal_to_world(n)).collect(),
        }
    }
}

/// An `n_side × n_side` grid of side `size` in the tangent plane at the surface point nearest
/// `centre` (turned by `spin` radians about the normal), projected onto the surface by
/// `project` (mold coordinates), displaced by `noise · gauss` along the normal, and placed by
/// `motion`.
#[allow(clippy::too_many_arguments)]
pub fn patch_with(
    project: impl Fn(DVec3) -> (DVec3, DVec3),
    centre: DVec3,
    spin: f64,
    size: f64,
    n_side: usize,
    motion: &Motion,
    noise: f64,
    rng: &mut Lcg,
) -> Patch {
    let (c, n) = project(centre);
    let a = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let e0 = (a - n * n.dot(a)).normalize();
    let e1 = DMat3::from_axis_angle(n, spin) * e0;
    let e2 = n.cross(e1);
    let mut out = Patch::default();
    let step = if n_side > 1 { size / (n_side - 1) as f64 } else { 0.0 };
    for i in 0..n_side {
        for j in 0..n_side {
            let (u, v) = (-0.5 * size + step * i as f64, -0.5 * size + step * j as f64);
            let (p, mut pn) = project(c + e1 * u + e2 * v);
            if pn.dot(n) < 0.0 {
                pn = -pn;
            }
            let p = p + pn * (noise * rng.gauss());
            out.points.push(motion.to_world(p));
            out.normals.push(motion.normal_to_world(pn));
        }
    }
    out
}

/// [`patch_with`] on a mold's base surface.
#[allow(clippy::too_many_arguments)]
pub fn patch(
    shape: &Shape,
    centre: DVec3,
    spin: f64,
    size: f64,
    n_side: usize,
    motion: &Motion,
    noise: f64,
    rng: &mut Lcg,
) -> Patch {
    patch_with(|q| shape.project(q), centre, spin, size, n_side, motion, noise, rng)
}

/// Closest point on the sphere |p| = radius, with the outward normal.
pub fn sphere_projection(radius: f64) -> impl Fn(DVec3) -> (DVec3, DVec3) {
    move |q: DVec3| {
        let n = q.normalize_or(DVec3::Z);
        (n * radius, n)
    }
}

/// A random shape of each analytic type in the ranges the tests use (cubics away from
/// umbilics), with the mold-space centre of a 2 m patch on it. Panics on custom.
pub fn random_shape(kind: MoldType, rng: &mut Lcg) -> (Shape, DVec3) {
    match kind {
        MoldType::Plane => (Shape::new(kind, &[]), DVec3::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), 0.0)),
        MoldType::Cylinder => {
            let r = rng.range(2.0, 20.0);
            (Shape::new(kind, &[r]), DVec3::new(0.0, rng.range(-5.0, 5.0), r))
        }
        MoldType::Cone => {
            let deg = rng.range(15.0, 75.0);
            let rho = rng.range(3.0, 15.0);
            let s0 = rho / deg.to_radians().sin();
            let (sa, ca) = deg.to_radians().sin_cos();
            (Shape::new(kind, &[deg]), DVec3::new(s0 * sa, 0.0, s0 * ca))
        }
        MoldType::Paraboloid => {
            let a = rng.sign() * rng.range(0.02, 0.3);
            let b = rng.sign() * rng.range(0.02, 0.3);
            let (x0, y0) = (rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
            (Shape::new(kind, &[a, b]), DVec3::new(x0, y0, 0.5 * (a * x0 * x0 + b * y0 * y0)))
        }
        MoldType::Torus => {
            let r = rng.range(2.0, 6.0);
            let big = r + rng.range(3.0, 10.0);
            let v = rng.range(-3.1, 3.1);
            (Shape::new(kind, &[big, r]), DVec3::new(big + r * v.cos(), 0.0, r * v.sin()))
        }
        MoldType::Cubic => {
            // Away from umbilics: with a ≈ b a turned frame (cubic terms turned with it) plus
            // a small slide fits almost exactly, and the parameters are not determined.
            let mut p = [0.0f64; 6];
            while (p[0] - p[1]).abs() < 0.02 {
                p[0] = rng.sign() * rng.range(0.02, 0.3);
                p[1] = rng.sign() * rng.range(0.02, 0.3);
            }
            for v in &mut p[2..] {
                *v = rng.range(-0.03, 0.03);
            }
            (Shape::new(kind, &p), DVec3::ZERO)
        }
        MoldType::Custom => panic!("custom has no analytic shape"),
    }
}
