// Panels and the reference-surface ghost (after common.wgsl).
// Colour modes (u.p0.x): 0 = per-vertex colour (mold type / mold reuse) as the albedo, in the
// material u.misc.w (matte, glass, metal); 1 = heat map of the per-vertex scalar between u.p0.y
// and u.p0.z (matte); 2 = reflection lines: thin dark lines where the reflected view ray's angle
// around the stripe axis crosses a multiple of 1 / u.zebra.x.

struct VIn {
    @location(0) pos: vec3<f32>,
    @location(1) nrm: vec3<f32>,
    @location(2) col: vec4<f32>,
    @location(3) scalar: f32,
    @location(4) panel: f32,
};

struct VOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) nrm: vec3<f32>,
    @location(2) col: vec4<f32>,
    @location(3) scalar: f32,
    @location(4) panel: f32,
};

@vertex
fn vs_main(v: VIn) -> VOut {
    var o: VOut;
    o.clip = u.view_proj * vec4<f32>(v.pos, 1.0);
    o.world = v.pos;
    o.nrm = v.nrm;
    o.col = v.col;
    o.scalar = v.scalar;
    o.panel = v.panel;
    return o;
}

// Blue - cyan - green - yellow - red; the same stops as www/colors.js draws in the colour bar.
fn heat(t: f32) -> vec3<f32> {
    let x = clamp(t, 0.0, 1.0) * 4.0;
    let c0 = vec3<f32>(0.19, 0.25, 0.80);
    let c1 = vec3<f32>(0.15, 0.70, 0.90);
    let c2 = vec3<f32>(0.30, 0.80, 0.35);
    let c3 = vec3<f32>(0.98, 0.85, 0.20);
    let c4 = vec3<f32>(0.85, 0.15, 0.12);
    if (x < 1.0) { return mix(c0, c1, x); }
    if (x < 2.0) { return mix(c1, c2, x - 1.0); }
    if (x < 3.0) { return mix(c2, c3, x - 2.0); }
    return mix(c3, c4, min(x - 3.0, 1.0));
}

/// The shading normal towards the viewer and whether it is the back face.
struct Side {
    n: vec3<f32>,
    back: bool,
};

fn side(n_in: vec3<f32>, v: vec3<f32>) -> Side {
    var s: Side;
    s.n = normalize(n_in);
    s.back = dot(s.n, v) < 0.0;
    if (s.back) { s.n = -s.n; }
    return s;
}

/// `a` (linear albedo) in the material `m`: 0 matte, 1 glass (fresnel reflection of the
/// environment over the tinted, lit panel colour), 2 metal (the environment tinted by the albedo).
fn material(a: vec3<f32>, n: vec3<f32>, v: vec3<f32>, m: f32) -> vec3<f32> {
    let matte = lit(a, n, v);
    if (m < 0.5) { return matte; }
    let r = reflect(-v, n);
    let e = env(r);
    let cos_t = max(dot(n, v), 0.0);
    let h = normalize(u.key.xyz + v);
    if (m < 1.5) {
        let f = min(fresnel(vec3<f32>(0.22), cos_t), vec3<f32>(0.8));
        let body = matte * vec3<f32>(0.82, 0.9, 0.93);
        let glint = u.key.w * 0.8 * pow(max(dot(n, h), 0.0), 300.0);
        return body * (vec3<f32>(1.0) - f) + e * f + vec3<f32>(glint);
    }
    let f = fresnel(a, cos_t);
    let glint = u.key.w * 0.6 * pow(max(dot(n, h), 0.0), 60.0);
    return e * f * 1.1 + 0.25 * matte + a * glint;
}

@fragment
fn fs_main(v: VOut) -> @location(0) vec4<f32> {
    let view = normalize(u.eye.xyz - v.world);
    let s = side(v.nrm, view);
    let mode = u.p0.x;
    var c: vec3<f32>;
    if (mode > 1.5) {
        let r = reflect(-view, s.n);
        let phase = (atan2(dot(r, u.zebra_b.xyz), dot(r, u.zebra_c.xyz)) - u.zebra.y) * u.zebra.x;
        let d = abs(fract(phase + 0.5) - 0.5);
        let w = min(fwidth(phase), 0.5);
        let line = 1.0 - smoothstep(w * 0.5 * u.zebra.z, w * (0.5 * u.zebra.z + 1.0), d);
        let paper = lit(vec3<f32>(0.8), s.n, view) * 0.35 + vec3<f32>(0.55);
        c = mix(paper, vec3<f32>(0.01), line);
    } else if (mode > 0.5) {
        let span = max(u.p0.z - u.p0.y, 1e-9);
        c = lit(srgb_to_linear(heat((v.scalar - u.p0.y) / span)), s.n, view);
    } else {
        c = material(srgb_to_linear(v.col.rgb), s.n, view, u.misc.w);
    }
    if (s.back) { c = c * u.sky.w; }
    if (u.p0.w >= 0.0 && abs(v.panel - u.p0.w) < 0.5) {
        c = mix(c, vec3<f32>(1.0, 0.89, 0.03), 0.45);
    }
    return vec4<f32>(to_target(c), 1.0);
}

struct GIn {
    @location(0) pos: vec3<f32>,
    @location(1) nrm: vec3<f32>,
};

@vertex
fn vs_ghost(g: GIn) -> VOut {
    var o: VOut;
    o.clip = u.view_proj * vec4<f32>(g.pos, 1.0);
    o.world = g.pos;
    o.nrm = g.nrm;
    o.col = vec4<f32>(0.75, 0.82, 0.95, 1.0);
    o.scalar = 0.0;
    o.panel = -1.0;
    return o;
}

@fragment
fn fs_ghost(v: VOut) -> @location(0) vec4<f32> {
    let view = normalize(u.eye.xyz - v.world);
    let s = side(v.nrm, view);
    var c = lit(srgb_to_linear(v.col.rgb), s.n, view);
    if (s.back) { c = c * u.sky.w; }
    return vec4<f32>(to_target(c), u.misc.x);
}
