// Panels and the reference-surface ghost.
// Colour modes (u.p0.x): 0 = per-vertex colour (mold type / mold reuse), 1 = heat map of the
// per-vertex scalar between u.p0.y and u.p0.z, 2 = reflection lines (zebra stripes).

struct Uniforms {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,      // camera position (model coordinates, relative to the centre)
    light: vec4<f32>,    // direction towards the key light
    p0: vec4<f32>,       // mode, scalar min, scalar max, selected panel (-1 = none)
    p1: vec4<f32>,       // zebra stripes, ghost alpha, 1 if the target is sRGB, line lift
};

@group(0) @binding(0) var<uniform> u: Uniforms;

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

fn to_target(c: vec3<f32>) -> vec3<f32> {
    // Colours are authored as display (sRGB) values; an sRGB target encodes them itself.
    if (u.p1.z > 0.5) { return pow(c, vec3<f32>(2.2)); }
    return c;
}

fn shade(base: vec3<f32>, n_in: vec3<f32>, world: vec3<f32>) -> vec3<f32> {
    let v = normalize(u.eye.xyz - world);
    var n = normalize(n_in);
    if (dot(n, v) < 0.0) { n = -n; }            // two-sided
    let l = normalize(u.light.xyz);
    let diff = max(dot(n, l), 0.0);
    let fill = 0.5 + 0.5 * n.z;                  // sky/ground hemisphere
    let h = normalize(l + v);
    let spec = pow(max(dot(n, h), 0.0), 40.0) * 0.25;
    return base * (0.25 + 0.55 * diff + 0.25 * fill) + vec3<f32>(spec);
}

@fragment
fn fs_main(v: VOut) -> @location(0) vec4<f32> {
    var base = v.col.rgb;
    let mode = u.p0.x;
    if (mode > 0.5 && mode < 1.5) {
        let span = max(u.p0.z - u.p0.y, 1e-9);
        base = heat((v.scalar - u.p0.y) / span);
    }
    var c = shade(base, v.nrm, v.world);
    if (mode > 1.5) {
        let view = normalize(v.world - u.eye.xyz);
        var n = normalize(v.nrm);
        if (dot(n, view) > 0.0) { n = -n; }
        let r = reflect(view, n);
        let s = sin(u.p1.x * asin(clamp(r.z, -1.0, 1.0)));
        let w = fwidth(s) + 1e-4;
        let stripe = smoothstep(-w, w, s);
        c = mix(vec3<f32>(0.08), vec3<f32>(0.95), stripe);
    }
    if (u.p0.w >= 0.0 && abs(v.panel - u.p0.w) < 0.5) {
        c = mix(c, vec3<f32>(1.0, 0.95, 0.2), 0.45);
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
    let c = shade(v.col.rgb, v.nrm, v.world);
    return vec4<f32>(to_target(c), u.p1.y);
}
