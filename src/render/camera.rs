//! Orbit camera around a target (z up): orbit, pan, zoom, fit-to-view (the model's projection
//! filling a given share of the canvas), the opening three-quarter view, and the picking ray.

use glam::{Mat4, Vec2, Vec3, Vec4};

/// An orbit camera; angles in radians, lengths in model units.
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    pub target: Vec3,
    pub distance: f32,
    pub yaw: f32,
    pub pitch: f32,
    pub fov_y: f32,
    /// Radius of the model's bounding sphere (for clip planes and pan speed).
    pub radius: f32,
    pub aspect: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera { target: Vec3::ZERO, distance: 10.0, yaw: -0.9, pitch: 0.35, fov_y: 45f32.to_radians(), radius: 5.0, aspect: 1.0 }
    }
}

impl Camera {
    /// The camera's unit right, up and back (target → eye) vectors.
    pub fn basis(&self) -> (Vec3, Vec3, Vec3) {
        let b = self.back();
        let right = Vec3::Z.cross(b).normalize_or(Vec3::X);
        (right, b.cross(right), b)
    }
    /// Unit vector from the target towards the eye.
    fn back(&self) -> Vec3 {
        Vec3::new(self.pitch.cos() * self.yaw.cos(), self.pitch.cos() * self.yaw.sin(), self.pitch.sin())
    }
    pub fn eye(&self) -> Vec3 {
        self.target + self.back() * self.distance
    }
    pub fn view_proj(&self) -> Mat4 {
        let near = (self.distance - self.radius * 2.0).max(self.distance * 0.01).max(1e-4);
        let far = self.distance + self.radius * 4.0;
        perspective_rh(self.fov_y, self.aspect.max(1e-3), near, far) * look_at_rh(self.eye(), self.target, Vec3::Z)
    }
    /// Frames a sphere of `radius` around `centre`, keeping the view direction.
    pub fn fit(&mut self, centre: Vec3, radius: f32) {
        self.target = centre;
        self.radius = radius.max(1e-4);
        let v = self.fov_y * 0.5;
        let half = v.min((self.aspect * v.tan()).atan()).max(1e-3);
        self.distance = self.radius / half.sin() * 1.05;
    }
    /// Frames `points` (model coordinates, inside a sphere of `radius` around the origin),
    /// keeping the view direction: the target moves to the middle of their projection and the
    /// distance makes it span `fill` (0..1) of the canvas's width or height, whichever binds.
    pub fn fit_points(&mut self, points: &[Vec3], radius: f32, fill: f32) {
        if points.is_empty() {
            return self.fit(Vec3::ZERO, radius);
        }
        self.radius = radius.max(1e-4);
        let (right, up, back) = self.basis();
        let ty = (self.fov_y * 0.5).tan();
        let tx = ty * self.aspect.max(1e-3);
        let (lo, hi) = points.iter().fold((Vec3::MAX, Vec3::MIN), |(l, h), p| (l.min(*p), h.max(*p)));
        let mut target = (lo + hi) * 0.5;
        let distance = |target: Vec3| {
            points.iter().fold(self.radius * 0.05, |d: f32, p| {
                let q = *p - target;
                let z = q.dot(back);
                d.max(q.dot(right).abs() / (fill * tx) + z).max(q.dot(up).abs() / (fill * ty) + z)
            })
        };
        for _ in 0..3 {
            let d = distance(target);
            let (mut a, mut b) = (Vec2::MAX, Vec2::MIN);
            for p in points {
                let q = *p - target;
                let depth = (d - q.dot(back)).max(1e-6);
                let s = Vec2::new(q.dot(right) / (depth * tx), q.dot(up) / (depth * ty));
                a = a.min(s);
                b = b.max(s);
            }
            let mid = (a + b) * 0.5;
            target += (right * mid.x * tx + up * mid.y * ty) * d;
        }
        self.target = target;
        self.distance = distance(target);
    }
    /// The opening view of a z-up model whose mean normal is `mean_normal`: three-quarter
    /// (40° round from the front the normals face), from a little above eye height (12°); a
    /// model that mostly faces up or down (a roof, a plate) from higher (35°).
    pub fn three_quarter(&mut self, mean_normal: Vec3) {
        let h = Vec2::new(mean_normal.x, mean_normal.y);
        let n = mean_normal.length();
        if n > 1e-6 && h.length() > 0.35 * n {
            self.yaw = h.y.atan2(h.x) + 40f32.to_radians();
            self.pitch = 12f32.to_radians();
        } else {
            self.yaw = -50f32.to_radians();
            self.pitch = 35f32.to_radians();
        }
    }
    /// Orbits by pixel deltas (a full drag across the canvas ≈ 1.5 turns).
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.01;
        self.pitch = (self.pitch + dy * 0.01).clamp(-1.55, 1.55);
    }
    /// Pans by pixel deltas for a canvas `height` pixels tall.
    pub fn pan(&mut self, dx: f32, dy: f32, height: f32) {
        let (right, up, _) = self.basis();
        let scale = 2.0 * self.distance * (self.fov_y * 0.5).tan() / height.max(1.0);
        self.target += (-right * dx + up * dy) * scale;
    }
    /// Zooms by a factor (> 1 moves away).
    pub fn zoom(&mut self, factor: f32) {
        self.distance = (self.distance * factor).clamp(self.radius * 0.02, self.radius * 50.0);
    }
    /// The ray through pixel (x, y) of a `w` × `h` canvas: origin and unit direction.
    pub fn ray(&self, x: f32, y: f32, w: f32, h: f32) -> (Vec3, Vec3) {
        let inv = self.view_proj().inverse();
        let ndc = (2.0 * x / w - 1.0, 1.0 - 2.0 * y / h);
        let unproject = |z: f32| {
            let p = inv * Vec4::new(ndc.0, ndc.1, z, 1.0);
            p.truncate() / p.w
        };
        let (a, b) = (unproject(0.0), unproject(1.0));
        (a, (b - a).normalize_or_zero())
    }
}

/// Right-handed perspective projection with depth in 0..1 (WebGPU clip space).
fn perspective_rh(fov_y: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let f = 1.0 / (0.5 * fov_y).tan();
    let r = far / (near - far);
    Mat4::from_cols(
        Vec4::new(f / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, f, 0.0, 0.0),
        Vec4::new(0.0, 0.0, r, -1.0),
        Vec4::new(0.0, 0.0, r * near, 0.0),
    )
}

/// Right-handed view matrix looking from `eye` at `target`.
fn look_at_rh(eye: Vec3, target: Vec3, up: Vec3) -> Mat4 {
    let f = (target - eye).normalize();
    let s = f.cross(up).normalize_or(Vec3::X);
    let u = s.cross(f);
    Mat4::from_cols(
        Vec4::new(s.x, u.x, -f.x, 0.0),
        Vec4::new(s.y, u.y, -f.y, 0.0),
        Vec4::new(s.z, u.z, -f.z, 0.0),
        Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// The nearest triangle hit by a ray (Möller–Trumbore): its index and the distance.
pub fn pick(positions: &[f32], indices: &[u32], origin: Vec3, dir: Vec3) -> Option<(usize, f32)> {
    let v = |i: u32| Vec3::new(positions[3 * i as usize], positions[3 * i as usize + 1], positions[3 * i as usize + 2]);
    let mut best: Option<(usize, f32)> = None;
    for (t, tri) in indices.chunks_exact(3).enumerate() {
        let (a, b, c) = (v(tri[0]), v(tri[1]), v(tri[2]));
        let (e1, e2) = (b - a, c - a);
        let p = dir.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-12 {
            continue;
        }
        let inv = 1.0 / det;
        let s = origin - a;
        let u = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let q = s.cross(e1);
        let w = dir.dot(q) * inv;
        if w < 0.0 || u + w > 1.0 {
            continue;
        }
        let d = e2.dot(q) * inv;
        if d > 0.0 && best.is_none_or(|(_, bd)| d < bd) {
            best = Some((t, d));
        }
    }
    best
}
