// Shared by every shader (prepended with concat!): the uniform block, sRGB conversions, the
// procedural sky-gradient environment and the lighting model. Colours in the uniforms are
// linear; the fragment shaders light in linear space and encode sRGB on output when the
// target is not an sRGB format (`u.misc.z`).

struct Uniforms {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,       // camera position (model coordinates, relative to the centre); .w = line depth offset (fraction of the eye distance)
    key: vec4<f32>,       // direction towards the key light; .w = its intensity
    fill: vec4<f32>,      // direction towards the fill light; .w = its intensity
    sky: vec4<f32>,       // hemisphere ambient from above (linear rgb); .w = back-face factor
    ground: vec4<f32>,    // hemisphere ambient from below (linear rgb); .w = specular strength
    p0: vec4<f32>,        // colour mode, scalar min, scalar max, selected panel (-1 = none)
    misc: vec4<f32>,      // ghost alpha, shininess, 1 if the target is sRGB, material (0 matte, 1 glass, 2 metal)
    zebra: vec4<f32>,     // stripes per radian, angle at the first stripe, line width (pixels), 0
    zebra_b: vec4<f32>,   // reflection-line frame: angle = atan2(r·b, r·c)
    zebra_c: vec4<f32>,
    ground_plane: vec4<f32>, // ground: z, centre x, centre y, 1 when drawn
    ground_size: vec4<f32>,  // ground: radius of the disc, fade start, contact height, shadow strength
    shadow_dir: vec4<f32>,   // direction the contact shadow is cast along (towards the ground)
    bg_top: vec4<f32>,    // background gradient (linear rgb); .w = 0 for a transparent background
    bg_bottom: vec4<f32>,
    env_zenith: vec4<f32>,   // the environment reflected by glass and metal (linear rgb)
    env_horizon: vec4<f32>,
    env_ground: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

fn linear_to_srgb(c_in: vec3<f32>) -> vec3<f32> {
    let c = clamp(c_in, vec3<f32>(0.0), vec3<f32>(1.0));
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - vec3<f32>(0.055);
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

/// A linear colour as the target wants it.
fn to_target(c: vec3<f32>) -> vec3<f32> {
    if (u.misc.z > 0.5) { return clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)); }
    return linear_to_srgb(c);
}

/// The procedural environment seen in direction `d` (unit): zenith to horizon above, a darker
/// ground below with a soft horizon line.
fn env(d: vec3<f32>) -> vec3<f32> {
    let t = d.z;
    if (t >= 0.0) {
        return mix(u.env_horizon.rgb, u.env_zenith.rgb, pow(t, 0.55));
    }
    return mix(u.env_horizon.rgb * 0.7, u.env_ground.rgb, smoothstep(0.0, 0.25, -t));
}

/// Lit colour of a matte surface of linear albedo `a` with unit normal `n` (towards the viewer)
/// seen from direction `v` (unit, towards the eye): hemisphere ambient + key and fill lights +
/// a Blinn-Phong highlight of the key light.
fn lit(a: vec3<f32>, n: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    let hemi = mix(u.ground.rgb, u.sky.rgb, 0.5 + 0.5 * n.z);
    let l = u.key.xyz;
    let diff = u.key.w * max(dot(n, l), 0.0) + u.fill.w * max(dot(n, u.fill.xyz), 0.0);
    let h = normalize(l + v);
    let spec = u.ground.w * u.key.w * pow(max(dot(n, h), 0.0), u.misc.y);
    return a * (hemi + vec3<f32>(diff)) + vec3<f32>(spec);
}

/// Schlick's fresnel term for reflectance `f0` at normal incidence.
fn fresnel(f0: vec3<f32>, cos_t: f32) -> vec3<f32> {
    let k = pow(1.0 - clamp(cos_t, 0.0, 1.0), 5.0);
    return f0 + (vec3<f32>(1.0) - f0) * k;
}
