//! The scene's parameters and their uniform block: the lights (key and fill, camera-relative,
//! and the sky/ground hemisphere ambient), the background gradient, the environment that glass
//! and metal reflect, the ground disc and its contact shadow, the reflection-line frame. The
//! values the shaders light with are the ones [`Lighting`] reports, so a test can compute a
//! pixel from them (shaders/common.wgsl has the formula).

use glam::Vec3;

use super::camera::Camera;

/// The exact sRGB decoding of one channel (display value 0..1 → linear).
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

fn lin([r, g, b]: [f32; 3]) -> Vec3 {
    Vec3::new(srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b))
}

/// Surface material of the panels in the colour modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Material {
    Matte = 0,
    /// Fresnel reflection of the environment over the tinted panel colour.
    Glass = 1,
    /// The environment reflected, tinted by the panel colour.
    Metal = 2,
}

/// The lights of a frame, world directions towards the lights (unit).
#[derive(Debug, Clone, Copy)]
pub struct Lighting {
    pub key: Vec3,
    pub key_intensity: f32,
    pub fill: Vec3,
    pub fill_intensity: f32,
    /// Hemisphere ambient (linear rgb) from above (+z) and from below.
    pub sky: Vec3,
    pub ground: Vec3,
    /// Back faces' colour is multiplied by this.
    pub back_factor: f32,
    /// Blinn-Phong highlight of the key light: strength and exponent.
    pub specular: f32,
    pub shininess: f32,
}

impl Lighting {
    /// The lights for `camera`: the key from the upper left in front of the model, the fill
    /// from the right, both turning with the camera so every side of the model is lit.
    pub fn for_camera(camera: &Camera) -> Lighting {
        let (right, up, back) = camera.basis();
        Lighting {
            key: (back * 0.65 + up * 0.55 - right * 0.5).normalize(),
            key_intensity: 0.85,
            fill: (back * 0.55 + right * 0.8 - up * 0.15).normalize(),
            fill_intensity: 0.25,
            sky: Vec3::new(0.30, 0.33, 0.38),
            ground: Vec3::new(0.14, 0.13, 0.12),
            back_factor: 0.55,
            specular: 0.12,
            shininess: 48.0,
        }
    }

    /// `[key xyz, key intensity, fill xyz, fill intensity, sky rgb, back factor, ground rgb,
    /// specular, shininess]`, for the page's debug hook.
    pub fn to_vec(&self) -> Vec<f32> {
        let mut v = Vec::with_capacity(18);
        v.extend_from_slice(&self.key.to_array());
        v.push(self.key_intensity);
        v.extend_from_slice(&self.fill.to_array());
        v.push(self.fill_intensity);
        v.extend_from_slice(&self.sky.to_array());
        v.push(self.back_factor);
        v.extend_from_slice(&self.ground.to_array());
        v.push(self.specular);
        v.push(self.shininess);
        v
    }
}

/// The ground disc under the model and the direction its contact shadow is cast along.
#[derive(Debug, Clone, Copy)]
pub struct Ground {
    pub z: f32,
    pub centre: [f32; 2],
    pub radius: f32,
}

impl Ground {
    /// A disc a little below the lowest point of the box `lo`..`hi`, three times its size.
    pub fn under(lo: Vec3, hi: Vec3) -> Ground {
        let size = (hi - lo).length().max(1e-4);
        Ground { z: lo.z - 0.002 * size, centre: [(lo.x + hi.x) * 0.5, (lo.y + hi.y) * 0.5], radius: 1.6 * size }
    }
}

/// The reflection-line frame of `camera`: stripes are lines of equal angle of the reflected
/// view ray around a diagonal screen axis (so kinks across seams of any direction break
/// them). Returns the unit vectors (b, c) with angle = atan2(r·b, r·c); c points to the eye,
/// so the angle is continuous over every face turned towards the camera.
pub fn zebra_frame(camera: &Camera) -> (Vec3, Vec3) {
    let (right, up, back) = camera.basis();
    let axis = (right + up).normalize();
    (back.cross(axis).normalize(), back)
}

/// The reflection-line angle's range over the vertices facing the eye (every `stride`-th),
/// or None when none does.
pub fn zebra_range(positions: &[f32], normals: &[f32], eye: Vec3, b: Vec3, c: Vec3) -> Option<(f32, f32)> {
    let n = (positions.len() / 3).min(normals.len() / 3);
    let stride = (n / 20000).max(1);
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for i in (0..n).step_by(stride) {
        let p = Vec3::from_slice(&positions[3 * i..3 * i + 3]);
        let mut nv = Vec3::from_slice(&normals[3 * i..3 * i + 3]).normalize_or_zero();
        let v = (eye - p).normalize_or_zero();
        let mut d = nv.dot(v);
        if d < 0.0 {
            nv = -nv;
            d = -d;
        }
        if d < 0.1 {
            continue;
        }
        let r = -v + nv * (2.0 * d);
        let a = r.dot(b).atan2(r.dot(c));
        lo = lo.min(a);
        hi = hi.max(a);
    }
    lo.is_finite().then_some((lo, hi))
}

/// Everything the uniform block holds besides the camera, per frame.
pub struct Frame {
    pub mode: f32,
    pub range: (f32, f32),
    pub selected: f32,
    pub ghost_alpha: f32,
    pub srgb_target: bool,
    pub material: Material,
    /// Stripes per radian and the angle of the first line.
    pub zebra: (f32, f32),
    pub ground: Option<Ground>,
    pub transparent: bool,
}

/// Line width of the reflection lines in pixels.
const ZEBRA_LINE_PX: f32 = 1.5;

/// The uniform block (`Uniforms` in shaders/common.wgsl) for `camera` and `f`.
pub fn uniforms(camera: &Camera, f: &Frame) -> [f32; 88] {
    let mut u = [0f32; 88];
    let light = Lighting::for_camera(camera);
    let mut put = |slot: usize, v: [f32; 4]| u[16 + 4 * slot..20 + 4 * slot].copy_from_slice(&v);
    let v4 = |v: Vec3, w: f32| [v.x, v.y, v.z, w];
    put(0, v4(camera.eye(), 0.003));
    put(1, v4(light.key, light.key_intensity));
    put(2, v4(light.fill, light.fill_intensity));
    put(3, v4(light.sky, light.back_factor));
    put(4, v4(light.ground, light.specular));
    put(5, [f.mode, f.range.0, f.range.1, f.selected]);
    put(6, [f.ghost_alpha, light.shininess, f.srgb_target as u32 as f32, f.material as u32 as f32]);
    put(7, [f.zebra.0, f.zebra.1, ZEBRA_LINE_PX, 0.0]);
    let (b, c) = zebra_frame(camera);
    put(8, v4(b, 0.0));
    put(9, v4(c, 0.0));
    let g = f.ground.unwrap_or(Ground { z: 0.0, centre: [0.0, 0.0], radius: 1.0 });
    put(10, [g.z, g.centre[0], g.centre[1], f.ground.is_some() as u32 as f32]);
    // Fade from 40% of the radius; the shadow fades over a quarter of the radius above the ground.
    put(11, [g.radius, 0.4 * g.radius, g.radius / 4.0, 0.5]);
    // Cast down, a little to the right and towards the eye, so the shadow shows beside the foot.
    let (right, _, back) = camera.basis();
    let side = Vec3::new(right.x * 0.3 + back.x * 0.8, right.y * 0.3 + back.y * 0.8, 0.0);
    let shadow = (side - Vec3::Z).normalize();
    put(12, v4(shadow, 0.0));
    put(13, v4(lin([0.80, 0.85, 0.91]), if f.transparent { 0.0 } else { 1.0 }));
    put(14, v4(lin([0.97, 0.97, 0.96]), 1.0));
    put(15, v4(lin([0.42, 0.60, 0.86]), 1.0));
    put(16, v4(lin([0.93, 0.94, 0.95]), 1.0));
    put(17, v4(lin([0.34, 0.32, 0.30]), 1.0));
    u[..16].copy_from_slice(&camera.view_proj().to_cols_array());
    u
}
